#include "engine/data/dataset.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <limits>
#include <mutex>
#include <system_error>
#include <unistd.h>
#include <utility>

#include <fmt/format.h>
#include <hdf5.h>

#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"
#include "engine/core/fatal.hpp"
#include "engine/core/rng.hpp"
#include "engine/data/hash.hpp"

namespace csro {

namespace {

// ---- errors ----------------------------------------------------------------------------------

[[noreturn]] void fail(const std::string& file, std::string key, std::string message,
                       std::string expected = {}, std::string found = {}, int exit_code = 2) {
  ErrorInfo info;
  info.file = file;
  info.key = std::move(key);
  info.expected = std::move(expected);
  info.found = std::move(found);
  info.message = std::move(message);
  info.exit_code = exit_code;
  throw Error(std::move(info));
}

// the innermost message of HDF5's error stack (the most specific one), then clears the stack
std::string h5_reason() {
  std::string out;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
        if (n == 0 && e->desc != nullptr) *static_cast<std::string*>(data) = e->desc;
        return 0;
      },
      &out);
  H5Eclear2(H5E_DEFAULT);
  return out.empty() ? std::string("no detail from HDF5") : out;
}

// ---- HDF5 plumbing ---------------------------------------------------------------------------

// the serial HDF5 build is not thread-safe: one lock for every HDF5 call of this module, taken
// with HDF5's own error printing switched off (we report in our words instead)
class H5Lock {
 public:
  H5Lock() : guard_(mutex()) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    H5Eclear2(H5E_DEFAULT);
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> guard_;
};

// an owned HDF5 identifier
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid(hid_t id, Closer closer) noexcept : id_(id), closer_(closer) {}
  ~Hid() { close(); }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;

  hid_t get() const noexcept { return id_; }
  bool ok() const noexcept { return id_ >= 0; }
  herr_t close() noexcept {
    herr_t rc = 0;
    if (id_ >= 0) rc = closer_(id_);
    id_ = -1;
    return rc;
  }

 private:
  hid_t id_;
  Closer closer_;
};

enum class Kind { f32, u8, i32 };

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::f32:
      return "float32";
    case Kind::u8:
      return "uint8";
    case Kind::i32:
      return "int32";
  }
  return "?";
}

hid_t file_type(Kind k) {
  switch (k) {
    case Kind::f32:
      return H5T_IEEE_F32LE;
    case Kind::u8:
      return H5T_STD_U8LE;
    case Kind::i32:
      return H5T_STD_I32LE;
  }
  return -1;
}

hid_t memory_type(Kind k) {
  switch (k) {
    case Kind::f32:
      return H5T_NATIVE_FLOAT;
    case Kind::u8:
      return H5T_NATIVE_UINT8;
    case Kind::i32:
      return H5T_NATIVE_INT32;
  }
  return -1;
}

// "float64", "int8", "string", ... for messages
std::string describe_type(hid_t t) {
  const H5T_class_t cls = H5Tget_class(t);
  const std::size_t bits = H5Tget_size(t) * 8;
  switch (cls) {
    case H5T_FLOAT:
      return fmt::format("float{}", bits);
    case H5T_INTEGER:
      return fmt::format("{}int{}", H5Tget_sign(t) == H5T_SGN_NONE ? "u" : "", bits);
    case H5T_STRING:
      return "string";
    case H5T_ENUM:
      return fmt::format("enum ({} bits)", bits);
    case H5T_COMPOUND:
      return "compound";
    case H5T_ARRAY:
      return "array";
    case H5T_VLEN:
      return "variable-length";
    default:
      return fmt::format("HDF5 type class {}", static_cast<int>(cls));
  }
}

bool type_matches(hid_t t, Kind k) {
  const H5T_class_t cls = H5Tget_class(t);
  const std::size_t size = H5Tget_size(t);
  switch (k) {
    case Kind::f32:
      return cls == H5T_FLOAT && size == 4;
    // h5py's uint8 and int8 both hold 0/1 flags; the values are checked after reading
    case Kind::u8:
      return cls == H5T_INTEGER && size == 1;
    case Kind::i32:
      return cls == H5T_INTEGER && size == 4 && H5Tget_sign(t) == H5T_SGN_2;
  }
  return false;
}

// ---- content validation (shared by the writer, the loader and TaskBuffer) -------------------

template <class T>
void check_count(const std::string& file, const char* key, std::span<const T> v, std::size_t rows,
                 std::size_t width) {
  if (v.size() != rows * width) {
    fail(file, key, "wrong size",
         width == 1 ? fmt::format("{} values (one per transition)", rows)
                    : fmt::format("{} x {} = {} values", rows, width, rows * width),
         fmt::format("{}", v.size()));
  }
}

void check_finite(const std::string& file, const char* key, std::span<const float> v,
                  std::size_t width) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      fail(file, key,
           width == 1 ? fmt::format("non-finite value at row {}", i)
                      : fmt::format("non-finite value at row {}, column {}", i / width, i % width),
           "finite float32", fmt::format("{}", v[i]));
    }
  }
}

void check_flags(const std::string& file, const TransitionArrays& d) {
  const std::size_t n = d.rewards.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (d.terminals[i] > 1)
      fail(file, "terminals", fmt::format("bad flag at row {}", i), "0 or 1",
           fmt::format("{}", d.terminals[i]));
    if (d.timeouts[i] > 1)
      fail(file, "timeouts", fmt::format("bad flag at row {}", i), "0 or 1",
           fmt::format("{}", d.timeouts[i]));
    if (d.timeouts[i] == 1 && d.terminals[i] == 0) {
      fail(file, "timeouts",
           fmt::format("row {} is a time-limit end but 'terminals' is 0 there (spec 7.2: every "
                       "trajectory's last transition is terminal)",
                       i));
    }
    if (d.behavior_step[i] < 0) {
      fail(file, "behavior_step", fmt::format("row {}", i), "a checkpoint step >= 0",
           fmt::format("{}", d.behavior_step[i]));
    }
  }
  if (n > 0 && d.terminals[n - 1] != 1) {
    fail(file, "terminals",
         fmt::format("the last transition (row {}) must end a trajectory (spec 7.2)", n - 1), "1",
         fmt::format("{}", d.terminals[n - 1]));
  }
}

void check_info(const std::string& file, const DatasetInfo& info) {
  if (info.obs_dim < 1)
    fail(file, "obs_dim", "bad attribute", ">= 1", fmt::format("{}", info.obs_dim));
  if (info.act_dim < 1)
    fail(file, "act_dim", "bad attribute", ">= 1", fmt::format("{}", info.act_dim));
  if (info.task_index < 0) {
    fail(file, "task_index", "bad attribute", ">= 0", fmt::format("{}", info.task_index));
  }
  check_finite(file, "task_params", info.task_params, 1);
}

// everything but the attribute checks against the caller's expectations
void validate(const std::string& file, const DatasetInfo& info, const TransitionArrays& d) {
  check_info(file, info);
  const std::size_t n = d.rewards.size();
  const auto s = static_cast<std::size_t>(info.obs_dim);
  const auto a = static_cast<std::size_t>(info.act_dim);
  if (n == 0) fail(file, "rewards", "empty dataset", "at least 1 transition", "0");
  if (n > 0xffffffffull)
    fail(file, "rewards", "too many transitions", "at most 2^32 - 1", fmt::format("{}", n));
  check_count(file, "observations", d.observations, n, s);
  check_count(file, "actions", d.actions, n, a);
  check_count(file, "next_observations", d.next_observations, n, s);
  check_count(file, "terminals", d.terminals, n, 1);
  check_count(file, "timeouts", d.timeouts, n, 1);
  check_count(file, "behavior_step", d.behavior_step, n, 1);
  check_finite(file, "observations", d.observations, s);
  check_finite(file, "actions", d.actions, a);
  check_finite(file, "rewards", d.rewards, 1);
  check_finite(file, "next_observations", d.next_observations, s);
  check_flags(file, d);
}

// ---- writing ---------------------------------------------------------------------------------

void write_key(hid_t fid, const std::string& file, const char* key, Kind kind, std::size_t rows,
               std::size_t width, bool matrix, const void* data) {
  const hsize_t dims[2] = {rows, width};
  Hid space(H5Screate_simple(matrix ? 2 : 1, dims, nullptr), H5Sclose);
  // no modification times in object headers: the same data gives the same bytes
  Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (!space.ok() || !dcpl.ok() || H5Pset_obj_track_times(dcpl.get(), 0) < 0) {
    fail(file, key, "HDF5 set-up failed: " + h5_reason(), {}, {}, 1);
  }
  Hid dset(H5Dcreate2(fid, key, file_type(kind), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
           H5Dclose);
  if (!dset.ok()) fail(file, key, "cannot create dataset: " + h5_reason(), {}, {}, 1);
  if (H5Dwrite(dset.get(), memory_type(kind), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    fail(file, key, "write failed: " + h5_reason(), {}, {}, 1);
  }
}

void write_attr(hid_t fid, const std::string& file, const char* name, hid_t ftype, hid_t mtype,
                hid_t space, const void* data) {
  Hid attr(H5Acreate2(fid, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  // a null dataspace holds no values: there is nothing to write
  if (!attr.ok() || (data != nullptr && H5Awrite(attr.get(), mtype, data) < 0)) {
    fail(file, name, "cannot write attribute: " + h5_reason(), {}, {}, 1);
  }
}

void write_int_attr(hid_t fid, const std::string& file, const char* name, std::int32_t v) {
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  write_attr(fid, file, name, H5T_STD_I32LE, H5T_NATIVE_INT32, space.get(), &v);
}

// variable-length UTF-8, which h5py reads back as str
void write_string_attr(hid_t fid, const std::string& file, const char* name, const std::string& v) {
  Hid type(H5Tcopy(H5T_C_S1), H5Tclose);
  if (!type.ok() || H5Tset_size(type.get(), H5T_VARIABLE) < 0 ||
      H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0) {
    fail(file, name, "HDF5 set-up failed: " + h5_reason(), {}, {}, 1);
  }
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  const char* p = v.c_str();
  write_attr(fid, file, name, type.get(), type.get(), space.get(), &p);
}

void write_float_array_attr(hid_t fid, const std::string& file, const char* name,
                            std::span<const float> v) {
  const hsize_t dims[1] = {v.size()};
  // an empty attribute has a null dataspace (HDF5 has no zero-length simple one for attributes)
  Hid space(v.empty() ? H5Screate(H5S_NULL) : H5Screate_simple(1, dims, nullptr), H5Sclose);
  write_attr(fid, file, name, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, space.get(),
             v.empty() ? nullptr : v.data());
}

// ---- the seal: a whole-file digest HDF5 never parses ------------------------------------------

// The first kSealBytes of a dataset file are an HDF5 user block (HDF5 and h5py skip it) holding
// "csro dataset seal 1\nsha256 <hex>\nbytes <N>\n", NUL-padded: the SHA-256 of bytes
// [kSealBytes, N) and the file's size N. The loader checks it before libhdf5 sees a byte, because
// HDF5 1.10's parser trusts damaged object headers (fuzzing found heap over-reads, a
// use-after-free and a hang inside H5Fopen/H5Aread: tests/fuzz/regressions/README.md).
constexpr std::size_t kSealBytes = 512;
constexpr std::string_view kSealMagic = "csro dataset seal 1\n";

// SHA-256 of the file's bytes from kSealBytes on, and its size; throws naming the file
std::pair<std::string, std::uint64_t> digest_after_seal(const std::string& file,
                                                        const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr)
    fail(file, {}, fmt::format("cannot open '{}': {}", path, std::strerror(errno)), {}, {}, 1);
  Sha256 h;
  std::vector<std::byte> buf(1 << 16);
  std::uint64_t size = 0;
  for (;;) {
    const std::size_t n = std::fread(buf.data(), 1, buf.size(), f);
    const std::size_t skip = size >= kSealBytes ? 0 : std::min<std::size_t>(n, kSealBytes - size);
    h.update(std::span<const std::byte>(buf.data() + skip, n - skip));
    size += n;
    if (n < buf.size()) break;
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) fail(file, {}, fmt::format("read error on '{}'", path), {}, {}, 1);
  return {to_hex(h.finish()), size};
}

std::string seal_text(const std::string& sha, std::uint64_t size) {
  return fmt::format("{}sha256 {}\nbytes {}\n", kSealMagic, sha, size);
}

// fills the user block of the closed file `tmp`
void write_seal(const std::string& file, const std::string& tmp) {
  const auto [sha, size] = digest_after_seal(file, tmp);
  std::string block = seal_text(sha, size);
  block.resize(kSealBytes, '\0');
  const int fd = ::open(tmp.c_str(), O_WRONLY);
  const bool ok =
      fd >= 0 && ::pwrite(fd, block.data(), block.size(), 0) == static_cast<ssize_t>(block.size());
  const int err = errno;
  if (fd >= 0) ::close(fd);
  if (!ok) fail(file, {}, fmt::format("cannot seal '{}': {}", tmp, std::strerror(err)), {}, {}, 1);
}

// refuses, before HDF5 opens it, a file whose seal is missing or does not match its bytes
void check_seal(const std::string& file) {
  std::string head(kSealBytes, '\0');
  {
    std::FILE* f = std::fopen(file.c_str(), "rb");
    if (f == nullptr)
      fail(file, {}, fmt::format("cannot open: {}", std::strerror(errno)), {}, {}, 1);
    head.resize(std::fread(head.data(), 1, head.size(), f));
    std::fclose(f);
  }
  const auto [sha, size] = digest_after_seal(file, file);
  if (head.size() < kSealBytes || head.compare(0, kSealMagic.size(), kSealMagic) != 0)
    fail(file, "seal",
         "no csro seal in the file's first 512 bytes: not a dataset csro wrote (format 2), or its "
         "start "
         "is damaged; collect this task again (remove the file)");
  const std::string want = seal_text(sha, size);
  if (head.compare(0, want.size(), want) != 0 ||
      head.find_first_not_of('\0', want.size()) != std::string::npos) {
    const std::string stored = head.substr(kSealMagic.size(), head.find('\0') - kSealMagic.size());
    fail(file, "seal",
         "the file's bytes do not match its seal (damaged or truncated after writing): collect "
         "this task "
         "again (remove the file)",
         want.substr(kSealMagic.size()), stored);
  }
}

// ---- reading ---------------------------------------------------------------------------------

std::int32_t read_int_attr(hid_t fid, const std::string& file, const char* name) {
  if (H5Aexists(fid, name) <= 0) fail(file, name, "missing attribute");
  Hid attr(H5Aopen(fid, name, H5P_DEFAULT), H5Aclose);
  Hid type(H5Aget_type(attr.get()), H5Tclose);
  Hid space(H5Aget_space(attr.get()), H5Sclose);
  if (!attr.ok() || !type.ok() || !space.ok())
    fail(file, name, "cannot open attribute: " + h5_reason());
  // any integer width: h5py stores Python ints as int64
  if (H5Tget_class(type.get()) != H5T_INTEGER) {
    fail(file, name, "wrong dtype", "integer", describe_type(type.get()));
  }
  if (H5Sget_simple_extent_npoints(space.get()) != 1) {
    fail(file, name, "wrong shape", "a scalar",
         fmt::format("{} values", H5Sget_simple_extent_npoints(space.get())));
  }
  std::int64_t v = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_INT64, &v) < 0)
    fail(file, name, "cannot read: " + h5_reason());
  if (v < INT32_MIN || v > INT32_MAX)
    fail(file, name, "out of range", "an int32", fmt::format("{}", v));
  return static_cast<std::int32_t>(v);
}

std::string read_string_attr(hid_t fid, const std::string& file, const char* name) {
  if (H5Aexists(fid, name) <= 0) fail(file, name, "missing attribute");
  Hid attr(H5Aopen(fid, name, H5P_DEFAULT), H5Aclose);
  Hid type(H5Aget_type(attr.get()), H5Tclose);
  Hid space(H5Aget_space(attr.get()), H5Sclose);
  if (!attr.ok() || !type.ok() || !space.ok())
    fail(file, name, "cannot open attribute: " + h5_reason());
  if (H5Tget_class(type.get()) != H5T_STRING) {
    fail(file, name, "wrong dtype", "string", describe_type(type.get()));
  }
  if (H5Sget_simple_extent_npoints(space.get()) != 1) {
    fail(file, name, "wrong shape", "a scalar string",
         fmt::format("{} values", H5Sget_simple_extent_npoints(space.get())));
  }
  const htri_t variable = H5Tis_variable_str(type.get());
  if (variable > 0) {
    Hid mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* p = nullptr;
    if (H5Aread(attr.get(), mem.get(), &p) < 0) fail(file, name, "cannot read: " + h5_reason());
    std::string s = p != nullptr ? std::string(p) : std::string();
    H5free_memory(p);
    return s;
  }
  // fixed length: read the raw bytes and stop at the first NUL (or trailing pad)
  const std::size_t n = H5Tget_size(type.get());
  std::string s(n, '\0');
  if (H5Aread(attr.get(), type.get(), s.data()) < 0)
    fail(file, name, "cannot read: " + h5_reason());
  s.resize(std::strlen(s.c_str()));
  if (H5Tget_strpad(type.get()) == H5T_STR_SPACEPAD) {
    while (!s.empty() && s.back() == ' ') s.pop_back();
  }
  return s;
}

std::vector<float> read_float_array_attr(hid_t fid, const std::string& file, const char* name) {
  if (H5Aexists(fid, name) <= 0) fail(file, name, "missing attribute");
  Hid attr(H5Aopen(fid, name, H5P_DEFAULT), H5Aclose);
  Hid type(H5Aget_type(attr.get()), H5Tclose);
  Hid space(H5Aget_space(attr.get()), H5Sclose);
  if (!attr.ok() || !type.ok() || !space.ok())
    fail(file, name, "cannot open attribute: " + h5_reason());
  if (H5Tget_class(type.get()) != H5T_FLOAT) {
    fail(file, name, "wrong dtype", "float array", describe_type(type.get()));
  }
  const H5S_class_t cls = H5Sget_simple_extent_type(space.get());
  if (cls == H5S_NULL) return {};
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (cls != H5S_SCALAR && rank != 1) {
    fail(file, name, "wrong rank", "a 1-d array", fmt::format("rank {}", rank));
  }
  std::vector<float> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
  if (!v.empty() && H5Aread(attr.get(), H5T_NATIVE_FLOAT, v.data()) < 0) {
    fail(file, name, "cannot read: " + h5_reason());
  }
  return v;
}

// The "checksum" attribute (see dataset.hpp): every array and every other attribute, each as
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
  info.format_version = read_int_attr(fid, file, "format_version");
  if (info.format_version != kDatasetFormatVersion) {
    fail(file, "format_version",
         info.format_version == 1
             ? "a dataset written before datasets carried checksums: collect it again"
             : "unsupported dataset format version",
         fmt::format("{}", kDatasetFormatVersion), fmt::format("{}", info.format_version));
  }
  info.env_name = read_string_attr(fid, file, "env_name");
  info.task_index = read_int_attr(fid, file, "task_index");
  info.task_params = read_float_array_attr(fid, file, "task_params");
  info.obs_dim = read_int_attr(fid, file, "obs_dim");
  info.act_dim = read_int_attr(fid, file, "act_dim");
  info.config_hash = read_string_attr(fid, file, "config_hash");
  check_info(file, info);
  return info;
}

// opens an HDF5 file for reading, telling apart "missing", "not HDF5" and "truncated/corrupt"
hid_t open_for_reading(const std::filesystem::path& path, const std::string& file) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) fail(file, {}, "dataset file does not exist");
  if (!std::filesystem::is_regular_file(status)) fail(file, {}, "not a regular file");
  check_seal(file);
  const htri_t is_hdf5 = H5Fis_hdf5(file.c_str());
  if (is_hdf5 == 0) fail(file, {}, "not an HDF5 file (no HDF5 signature)");
  const hid_t fid = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (fid < 0) {
    fail(file, {}, "HDF5 cannot open the file (truncated or corrupt): " + h5_reason());
  }
  return fid;
}

// Opens `key`, checks dtype, rank, width and length (rows == 0: this key sets the length), and
// reads it into out.
template <class T>
void read_key(hid_t fid, const std::string& file, const char* key, Kind kind, bool matrix,
              std::size_t width, const char* width_name, hsize_t& rows, std::vector<T>& out) {
  const htri_t exists = H5Lexists(fid, key, H5P_DEFAULT);
  if (exists <= 0) fail(file, key, "missing key");
  Hid dset(H5Dopen2(fid, key, H5P_DEFAULT), H5Dclose);
  if (!dset.ok()) fail(file, key, "cannot open dataset: " + h5_reason());
  Hid type(H5Dget_type(dset.get()), H5Tclose);
  Hid space(H5Dget_space(dset.get()), H5Sclose);
  if (!type.ok() || !space.ok()) fail(file, key, "cannot read the header: " + h5_reason());
  if (!type_matches(type.get(), kind))
    fail(file, key, "wrong dtype", kind_name(kind), describe_type(type.get()));

  const int rank = H5Sget_simple_extent_ndims(space.get());
  const int want_rank = matrix ? 2 : 1;
  if (rank != want_rank) {
    fail(file, key, "wrong rank",
         matrix ? fmt::format("rank 2 (N x {})", width) : std::string("rank 1 (N)"),
         fmt::format("rank {}", rank));
  }
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  if (matrix && dims[1] != width) {
    fail(file, key, "wrong width", fmt::format("{} columns ({})", width, width_name),
         fmt::format("{}", dims[1]));
  }
  if (rows == 0) {
    if (dims[0] == 0) fail(file, key, "empty dataset", "at least 1 row", "0");
    rows = dims[0];
  } else if (dims[0] != rows) {
    fail(file, key, "length mismatch", fmt::format("{} rows (as in 'observations')", rows),
         fmt::format("{}", dims[0]));
  }

  const hsize_t count[2] = {rows, matrix ? width : 1};
  // the sizes come from the file: they must describe bytes that are there before anything is
  // allocated for them (the writer stores every array contiguous and unfiltered)
  const hsize_t stored = H5Dget_storage_size(dset.get());
  hsize_t file_bytes = 0;
  if (H5Fget_filesize(fid, &file_bytes) < 0)
    fail(file, key, "cannot read the file's size: " + h5_reason());
  if (rows > std::numeric_limits<hsize_t>::max() / count[1] / sizeof(T) ||
      stored != rows * count[1] * sizeof(T) || stored > file_bytes)
    fail(file, key,
         "the array's header and its stored bytes disagree (damaged or not written by csro)",
         fmt::format("{} x {} values of {} bytes", rows, count[1], sizeof(T)),
         fmt::format("{} bytes stored", stored));
  Hid mem(H5Screate_simple(want_rank, count, nullptr), H5Sclose);
  if (!mem.ok()) fail(file, key, "HDF5 set-up failed: " + h5_reason());
  out.resize(static_cast<std::size_t>(rows * count[1]));
  if (H5Dread(dset.get(), memory_type(kind), mem.get(), space.get(), H5P_DEFAULT, out.data()) < 0) {
    fail(file, key, "read failed (corrupt data?): " + h5_reason());
  }
}

}  // namespace

// ---- write_dataset ---------------------------------------------------------------------------

void write_dataset(const std::filesystem::path& path, const DatasetInfo& info,
                   const TransitionArrays& data) {
  const std::string file = path.string();
  validate(file, info, data);
  const std::size_t n = data.rewards.size();
  const auto s = static_cast<std::size_t>(info.obs_dim);
  const auto a = static_cast<std::size_t>(info.act_dim);
  // unique per process and call: another writer's temporary is never touched (cleared only under
  // the directory's lock, by remove_stale_temporaries)
  const std::string tmp = temporary_name(path).string();

  H5Lock lock;
  // removes the temporary on any failure, so nothing half-written survives
  struct TempGuard {
    const std::string& name;
    bool committed = false;
    ~TempGuard() {
      if (!committed) ::unlink(name.c_str());
    }
  } guard{tmp};
  {
    Hid fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    if (!fcpl.ok() || H5Pset_obj_track_times(fcpl.get(), 0) < 0 ||
        H5Pset_userblock(fcpl.get(), kSealBytes) < 0) {  // room for the seal
      fail(file, {}, "HDF5 set-up failed: " + h5_reason(), {}, {}, 1);
    }
    Hid fid(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, fcpl.get(), H5P_DEFAULT), H5Fclose);
    if (!fid.ok())
      fail(file, {}, fmt::format("cannot create '{}': {}", tmp, h5_reason()), {}, {}, 1);
    const hid_t f = fid.get();
    write_key(f, file, "observations", Kind::f32, n, s, true, data.observations.data());
    write_key(f, file, "actions", Kind::f32, n, a, true, data.actions.data());
    write_key(f, file, "rewards", Kind::f32, n, 1, false, data.rewards.data());
    write_key(f, file, "next_observations", Kind::f32, n, s, true, data.next_observations.data());
    write_key(f, file, "terminals", Kind::u8, n, 1, false, data.terminals.data());
    write_key(f, file, "timeouts", Kind::u8, n, 1, false, data.timeouts.data());
    write_key(f, file, "behavior_step", Kind::i32, n, 1, false, data.behavior_step.data());
    write_int_attr(f, file, "format_version", kDatasetFormatVersion);
    write_string_attr(f, file, "env_name", info.env_name);
    write_int_attr(f, file, "task_index", info.task_index);
    write_float_array_attr(f, file, "task_params", info.task_params);
    write_int_attr(f, file, "obs_dim", info.obs_dim);
    write_int_attr(f, file, "act_dim", info.act_dim);
    write_string_attr(f, file, "config_hash", info.config_hash);
    write_string_attr(f, file, "checksum",
                      dataset_checksum(info, data));  // last, over all the rest
    if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0 || fid.close() < 0) {
      fail(file, {}, fmt::format("cannot finish '{}' (disk full?): {}", tmp, h5_reason()), {}, {},
           1);
    }
  }
  write_seal(file, tmp);
  guard.committed = true;  // commit_temporary removes it itself on failure
  commit_temporary(tmp, path);
}

// ---- DatasetBuilder --------------------------------------------------------------------------

DatasetBuilder::DatasetBuilder(DatasetInfo info) : info_(std::move(info)) {
  check_info("dataset builder", info_);
}

void DatasetBuilder::add(std::span<const float> obs, std::span<const float> action, float reward,
                         std::span<const float> next_obs, std::int32_t behavior_step) {
  const auto s = static_cast<std::size_t>(info_.obs_dim);
  const auto a = static_cast<std::size_t>(info_.act_dim);
  const std::string origin = "dataset builder";
  check_count(origin, "observations", obs, 1, s);
  check_count(origin, "actions", action, 1, a);
  check_count(origin, "next_observations", next_obs, 1, s);
  obs_.insert(obs_.end(), obs.begin(), obs.end());
  act_.insert(act_.end(), action.begin(), action.end());
  rewards_.push_back(reward);
  next_obs_.insert(next_obs_.end(), next_obs.begin(), next_obs.end());
  terminals_.push_back(0);
  timeouts_.push_back(0);
  behavior_step_.push_back(behavior_step);
  ++open_;
}

void DatasetBuilder::end_trajectory(bool time_limit) {
  if (open_ == 0)
    fail("dataset builder", "terminals", "end_trajectory with no transition since the last end");
  terminals_.back() = 1;
  timeouts_.back() = time_limit ? 1 : 0;
  open_ = 0;
}

void DatasetBuilder::add_trajectory(std::span<const float> observations,
                                    std::span<const float> actions, std::span<const float> rewards,
                                    std::span<const float> next_observations,
                                    std::int32_t behavior_step, bool time_limit) {
  const auto s = static_cast<std::size_t>(info_.obs_dim);
  const auto a = static_cast<std::size_t>(info_.act_dim);
  const std::size_t t = rewards.size();
  const std::string origin = "dataset builder";
  if (t == 0) fail(origin, "rewards", "empty trajectory", "at least 1 transition", "0");
  check_count(origin, "observations", observations, t, s);
  check_count(origin, "actions", actions, t, a);
  check_count(origin, "next_observations", next_observations, t, s);
  for (std::size_t i = 0; i < t; ++i) {
    add(observations.subspan(i * s, s), actions.subspan(i * a, a), rewards[i],
        next_observations.subspan(i * s, s), behavior_step);
  }
  end_trajectory(time_limit);
}

TransitionArrays DatasetBuilder::arrays() const noexcept {
  return {obs_, act_, rewards_, next_obs_, terminals_, timeouts_, behavior_step_};
}

void DatasetBuilder::write(const std::filesystem::path& path) const {
  if (open_ != 0) {
    fail(path.string(), "terminals",
         fmt::format("a trajectory of {} transitions is still open (call end_trajectory)", open_));
  }
  write_dataset(path, info_, arrays());
}

// ---- TaskBuffer ------------------------------------------------------------------------------

TaskBuffer::TaskBuffer(DatasetInfo info, const TransitionArrays& data, const std::string& origin)
    : info_(std::move(info)) {
  validate(origin, info_, data);
  obs_.assign(data.observations.begin(), data.observations.end());
  act_.assign(data.actions.begin(), data.actions.end());
  rewards_.assign(data.rewards.begin(), data.rewards.end());
  next_obs_.assign(data.next_observations.begin(), data.next_observations.end());
  terminals_.assign(data.terminals.begin(), data.terminals.end());
  timeouts_.assign(data.timeouts.begin(), data.timeouts.end());
  behavior_step_.assign(data.behavior_step.begin(), data.behavior_step.end());
}

TransitionArrays TaskBuffer::arrays() const noexcept {
  return {obs_, act_, rewards_, next_obs_, terminals_, timeouts_, behavior_step_};
}

void TaskBuffer::sample(Rng& rng, std::size_t batch, const BatchOut& out) const noexcept {
  CSRO_ASSERT(!rewards_.empty());
  CSRO_ASSERT(out.observations != nullptr && out.actions != nullptr && out.rewards != nullptr &&
              out.next_observations != nullptr && out.terminals != nullptr);
  const auto n = static_cast<std::uint32_t>(rewards_.size());
  const std::size_t s = obs_dim();
  const std::size_t a = act_dim();
  for (std::size_t b = 0; b < batch; ++b) {
    const std::uint32_t i = rng.below(n);
    std::memcpy(out.observations + b * s, obs_.data() + std::size_t{i} * s, s * sizeof(float));
    std::memcpy(out.actions + b * a, act_.data() + std::size_t{i} * a, a * sizeof(float));
    out.rewards[b] = rewards_[i];
    std::memcpy(out.next_observations + b * s, next_obs_.data() + std::size_t{i} * s,
                s * sizeof(float));
    out.terminals[b] = terminals_[i] != 0 ? 1.0f : 0.0f;
    if (out.rows != nullptr) out.rows[b] = i;
  }
}

// ---- loading ---------------------------------------------------------------------------------

DatasetInfo read_dataset_info(const std::filesystem::path& path) {
  const std::string file = path.string();
  H5Lock lock;
  Hid fid(open_for_reading(path, file), H5Fclose);
  return read_info(fid.get(), file);
}

TaskBuffer load_dataset(const std::filesystem::path& path, const DatasetExpect& expect) {
  const std::string file = path.string();
  if (expect.obs_dim < 1 || expect.act_dim < 1) {
    fail(file, {}, "load_dataset needs the expected sizes", "obs_dim >= 1 and act_dim >= 1",
         fmt::format("obs_dim {}, act_dim {}", expect.obs_dim, expect.act_dim));
  }
  TaskBuffer buf;
  {
    H5Lock lock;
    Hid fid(open_for_reading(path, file), H5Fclose);
    const hid_t f = fid.get();
    buf.info_ = read_info(f, file);
    const DatasetInfo& info = buf.info_;
    // the run-level mismatches first: they say "wrong run", whatever else is wrong
    if (!expect.config_hash.empty() && info.config_hash != expect.config_hash) {
      fail(file, "config_hash",
           fmt::format("written by config hash {}, this run has {}", info.config_hash,
                       expect.config_hash));
    }
    if (!expect.env_name.empty() && info.env_name != expect.env_name) {
      fail(file, "env_name", "dataset of another environment", std::string(expect.env_name),
           info.env_name);
    }
    const auto s = static_cast<std::size_t>(expect.obs_dim);
    const auto a = static_cast<std::size_t>(expect.act_dim);
    hsize_t rows = 0;
    read_key(f, file, "observations", Kind::f32, true, s, "obs_dim", rows, buf.obs_);
    read_key(f, file, "actions", Kind::f32, true, a, "act_dim", rows, buf.act_);
    read_key(f, file, "rewards", Kind::f32, false, 1, "", rows, buf.rewards_);
    read_key(f, file, "next_observations", Kind::f32, true, s, "obs_dim", rows, buf.next_obs_);
    read_key(f, file, "terminals", Kind::u8, false, 1, "", rows, buf.terminals_);
    read_key(f, file, "timeouts", Kind::u8, false, 1, "", rows, buf.timeouts_);
    read_key(f, file, "behavior_step", Kind::i32, false, 1, "", rows, buf.behavior_step_);
    // the attributes must describe the arrays they sit beside
    if (info.obs_dim != expect.obs_dim) {
      fail(file, "obs_dim", "attribute disagrees with the datasets' width",
           fmt::format("{}", expect.obs_dim), fmt::format("{}", info.obs_dim));
    }
    if (info.act_dim != expect.act_dim) {
      fail(file, "act_dim", "attribute disagrees with the datasets' width",
           fmt::format("{}", expect.act_dim), fmt::format("{}", info.act_dim));
    }
    // the content rules first, so a damaged value that breaks one is named by row and key; the
    // checksum then catches every change that still looks valid
    validate(file, buf.info_, buf.arrays());
    const std::string stored = read_string_attr(f, file, "checksum");
    const std::string computed = dataset_checksum(info, buf.arrays());
    if (stored != computed)
      fail(file, "checksum",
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
