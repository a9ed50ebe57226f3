#include "engine/data/dataset_file.hpp"

#include <cstddef>
#include <span>
#include <string>
#include <system_error>
#include <unistd.h>

#include <fmt/format.h>

#include "engine/core/atomic_file.hpp"
#include "engine/data/dataset_checks.hpp"
#include "engine/data/dataset_error.hpp"
#include "engine/data/dataset_seal.hpp"
#include "engine/data/hash.hpp"
#include "engine/data/hdf5_file.hpp"

namespace csro {

namespace {

// The "checksum" attribute (see dataset_file.hpp): every array and every other attribute, each as
// its name, a NUL, its byte length (u64 little-endian) and its bytes, in the file's order.
std::string dataset_checksum(const DatasetInfo& info, const TransitionArrays& d) {
  Sha256 h;
  auto put = [&](std::string_view name, const void* data, std::size_t bytes) {
    h.update(std::as_bytes(std::span(name.data(), name.size() + 1)));  // the NUL included
    const std::uint64_t n = bytes;
    h.update(std::as_bytes(std::span(&n, 1)));
    h.update(std::span(static_cast<const std::byte*>(data), bytes));
  };
  auto put_span = [&](std::string_view name, auto span) {
    put(name, span.data(), span.size_bytes());
  };
  put_span("observations", d.observations);
  put_span("actions", d.actions);
  put_span("rewards", d.rewards);
  put_span("next_observations", d.next_observations);
  put_span("terminals", d.terminals);
  put_span("timeouts", d.timeouts);
  put_span("behavior_step", d.behavior_step);
  put("format_version", &info.format_version, sizeof info.format_version);
  put("env_name", info.env_name.data(), info.env_name.size());
  put("task_index", &info.task_index, sizeof info.task_index);
  put_span("task_params", std::span<const float>(info.task_params));
  put("obs_dim", &info.obs_dim, sizeof info.obs_dim);
  put("act_dim", &info.act_dim, sizeof info.act_dim);
  put("config_hash", info.config_hash.data(), info.config_hash.size());
  return "sha256:" + to_hex(h.finish());
}

DatasetInfo read_info(hid_t fid, const std::string& file) {
  DatasetInfo info;
  // the version first: another version may lay everything else out differently
  info.format_version = h5::read_int_attr(fid, file, "format_version");
  if (info.format_version != kDatasetFormatVersion) {
    throw_dataset_error(
        file, "format_version",
        info.format_version == 1
            ? "a dataset written before datasets carried checksums: collect it again"
            : "unsupported dataset format version",
        fmt::format("{}", kDatasetFormatVersion), fmt::format("{}", info.format_version));
  }
  info.env_name = h5::read_string_attr(fid, file, "env_name");
  info.task_index = h5::read_int_attr(fid, file, "task_index");
  info.task_params = h5::read_float_array_attr(fid, file, "task_params");
  info.obs_dim = h5::read_int_attr(fid, file, "obs_dim");
  info.act_dim = h5::read_int_attr(fid, file, "act_dim");
  info.config_hash = h5::read_string_attr(fid, file, "config_hash");
  check_dataset_info(file, info);
  return info;
}

// opens an HDF5 file for reading, telling apart "missing", "not HDF5" and "truncated/corrupt"
hid_t open_for_reading(const std::filesystem::path& path, const std::string& file) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status))
    throw_dataset_error(file, {}, "dataset file does not exist");
  if (!std::filesystem::is_regular_file(status))
    throw_dataset_error(file, {}, "not a regular file");
  check_dataset_seal(file);
  const htri_t is_hdf5 = H5Fis_hdf5(file.c_str());
  if (is_hdf5 == 0) throw_dataset_error(file, {}, "not an HDF5 file (no HDF5 signature)");
  const hid_t fid = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (fid < 0) {
    throw_dataset_error(file, {},
                        "HDF5 cannot open the file (truncated or corrupt): " + h5::reason());
  }
  return fid;
}

}  // namespace

void write_dataset(const std::filesystem::path& path, const DatasetInfo& info,
                   const TransitionArrays& data) {
  const std::string file = path.string();
  validate_dataset(file, info, data);
  const std::size_t n = data.rewards.size();
  const auto s = static_cast<std::size_t>(info.obs_dim);
  const auto a = static_cast<std::size_t>(info.act_dim);
  // unique per process and call: another writer's temporary is never touched (cleared only under
  // the directory's lock, by remove_stale_temporaries)
  const std::string tmp = temporary_name(path).string();

  h5::Lock lock;
  // removes the temporary on any failure, so nothing half-written survives
  struct TempGuard {
    const std::string& name;
    bool committed = false;
    ~TempGuard() {
      if (!committed) ::unlink(name.c_str());
    }
  } guard{tmp};
  {
    h5::Hid fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    if (!fcpl.ok() || H5Pset_obj_track_times(fcpl.get(), 0) < 0 ||
        H5Pset_userblock(fcpl.get(), kDatasetSealBytes) < 0) {  // room for the seal
      throw_dataset_error(file, {}, "HDF5 set-up failed: " + h5::reason(), {}, {}, 1);
    }
    h5::Hid fid(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, fcpl.get(), H5P_DEFAULT), H5Fclose);
    if (!fid.ok())
      throw_dataset_error(file, {}, fmt::format("cannot create '{}': {}", tmp, h5::reason()), {},
                          {}, 1);
    const hid_t f = fid.get();
    h5::write_key(f, file, "observations", h5::Kind::f32, n, s, true, data.observations.data());
    h5::write_key(f, file, "actions", h5::Kind::f32, n, a, true, data.actions.data());
    h5::write_key(f, file, "rewards", h5::Kind::f32, n, 1, false, data.rewards.data());
    h5::write_key(f, file, "next_observations", h5::Kind::f32, n, s, true,
                  data.next_observations.data());
    h5::write_key(f, file, "terminals", h5::Kind::u8, n, 1, false, data.terminals.data());
    h5::write_key(f, file, "timeouts", h5::Kind::u8, n, 1, false, data.timeouts.data());
    h5::write_key(f, file, "behavior_step", h5::Kind::i32, n, 1, false, data.behavior_step.data());
    h5::write_int_attr(f, file, "format_version", kDatasetFormatVersion);
    h5::write_string_attr(f, file, "env_name", info.env_name);
    h5::write_int_attr(f, file, "task_index", info.task_index);
    h5::write_float_array_attr(f, file, "task_params", info.task_params);
    h5::write_int_attr(f, file, "obs_dim", info.obs_dim);
    h5::write_int_attr(f, file, "act_dim", info.act_dim);
    h5::write_string_attr(f, file, "config_hash", info.config_hash);
    h5::write_string_attr(f, file, "checksum",
                          dataset_checksum(info, data));  // last, over all the rest
    if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0 || fid.close() < 0) {
      throw_dataset_error(file, {},
                          fmt::format("cannot finish '{}' (disk full?): {}", tmp, h5::reason()), {},
                          {}, 1);
    }
  }
  write_dataset_seal(file, tmp);
  guard.committed = true;  // commit_temporary removes it itself on failure
  commit_temporary(tmp, path);
}

DatasetInfo read_dataset_info(const std::filesystem::path& path) {
  const std::string file = path.string();
  h5::Lock lock;
  h5::Hid fid(open_for_reading(path, file), H5Fclose);
  return read_info(fid.get(), file);
}

TaskBuffer load_dataset(const std::filesystem::path& path, const DatasetExpect& expect) {
  const std::string file = path.string();
  if (expect.obs_dim < 1 || expect.act_dim < 1) {
    throw_dataset_error(file, {}, "load_dataset needs the expected sizes",
                        "obs_dim >= 1 and act_dim >= 1",
                        fmt::format("obs_dim {}, act_dim {}", expect.obs_dim, expect.act_dim));
  }
  TaskBuffer buf;
  {
    h5::Lock lock;
    h5::Hid fid(open_for_reading(path, file), H5Fclose);
    const hid_t f = fid.get();
    buf.info_ = read_info(f, file);
    const DatasetInfo& info = buf.info_;
    // the run-level mismatches first: they say "wrong run", whatever else is wrong
    if (!expect.config_hash.empty() && info.config_hash != expect.config_hash) {
      throw_dataset_error(file, "config_hash",
                          fmt::format("written by config hash {}, this run has {}",
                                      info.config_hash, expect.config_hash));
    }
    if (!expect.env_name.empty() && info.env_name != expect.env_name) {
      throw_dataset_error(file, "env_name", "dataset of another environment",
                          std::string(expect.env_name), info.env_name);
    }
    const auto s = static_cast<std::size_t>(expect.obs_dim);
    const auto a = static_cast<std::size_t>(expect.act_dim);
    hsize_t rows = 0;
    h5::read_key(f, file, "observations", h5::Kind::f32, true, s, "obs_dim", rows, buf.obs_);
    h5::read_key(f, file, "actions", h5::Kind::f32, true, a, "act_dim", rows, buf.act_);
    h5::read_key(f, file, "rewards", h5::Kind::f32, false, 1, "", rows, buf.rewards_);
    h5::read_key(f, file, "next_observations", h5::Kind::f32, true, s, "obs_dim", rows,
                 buf.next_obs_);
    h5::read_key(f, file, "terminals", h5::Kind::u8, false, 1, "", rows, buf.terminals_);
    h5::read_key(f, file, "timeouts", h5::Kind::u8, false, 1, "", rows, buf.timeouts_);
    h5::read_key(f, file, "behavior_step", h5::Kind::i32, false, 1, "", rows, buf.behavior_step_);
    // the attributes must describe the arrays they sit beside
    if (info.obs_dim != expect.obs_dim) {
      throw_dataset_error(file, "obs_dim", "attribute disagrees with the datasets' width",
                          fmt::format("{}", expect.obs_dim), fmt::format("{}", info.obs_dim));
    }
    if (info.act_dim != expect.act_dim) {
      throw_dataset_error(file, "act_dim", "attribute disagrees with the datasets' width",
                          fmt::format("{}", expect.act_dim), fmt::format("{}", info.act_dim));
    }
    // the content rules first, so a damaged value that breaks one is named by row and key; the
    // checksum then catches every change that still looks valid
    validate_dataset(file, buf.info_, buf.arrays());
    const std::string stored = h5::read_string_attr(f, file, "checksum");
    const std::string computed = dataset_checksum(info, buf.arrays());
    if (stored != computed)
      throw_dataset_error(
          file, "checksum",
          "the file's contents do not match its checksum (damaged after writing): collect this "
          "task again (remove the file)",
          computed, stored);
  }
  // the last max_rows transitions, as a ring buffer of that capacity would hold them
  if (expect.max_rows > 0 && expect.max_rows < buf.rewards_.size()) {
    const std::size_t drop = buf.rewards_.size() - expect.max_rows;
    const auto s = static_cast<std::ptrdiff_t>(expect.obs_dim);
    const auto a = static_cast<std::ptrdiff_t>(expect.act_dim);
    const auto d = static_cast<std::ptrdiff_t>(drop);
    buf.obs_.erase(buf.obs_.begin(), buf.obs_.begin() + d * s);
    buf.act_.erase(buf.act_.begin(), buf.act_.begin() + d * a);
    buf.rewards_.erase(buf.rewards_.begin(), buf.rewards_.begin() + d);
    buf.next_obs_.erase(buf.next_obs_.begin(), buf.next_obs_.begin() + d * s);
    buf.terminals_.erase(buf.terminals_.begin(), buf.terminals_.begin() + d);
    buf.timeouts_.erase(buf.timeouts_.begin(), buf.timeouts_.begin() + d);
    buf.behavior_step_.erase(buf.behavior_step_.begin(), buf.behavior_step_.begin() + d);
  }
  return buf;
}

}  // namespace csro
