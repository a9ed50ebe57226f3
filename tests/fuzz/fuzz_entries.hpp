// The entry points of the libFuzzer targets (one fuzz_<name>.cpp each) and of the regression test
// that replays their findings (tests/engine/test_fuzz_regressions.cpp): each takes one input,
// hands it to an engine parser and swallows a csro::Error, the promised outcome of bad input.
// Anything else escaping (another exception type, e.g. nlohmann::json's, std::bad_alloc or
// std::filesystem_error), a crash, a sanitizer report, a hang or unbounded memory is a finding.
//
// The loaders that take a path (datasets, checkpoints) get the bytes through a scratch file,
// per process (`csro-fuzz-<pid>-<tag>` in $TMPDIR, else /dev/shm, else /tmp), written once per
// execution and removed after it: a fresh inode each time, so HDF5's table of open files can
// never hand back a previous input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <unistd.h>
#include <vector>

#include "engine/config/config.hpp"
#include "engine/core/error.hpp"
#include "engine/data/checkpoint.hpp"
#include "engine/data/dataset.hpp"
#include "engine/data/hash.hpp"
#include "engine/report/data_diag.hpp"
#include "engine/report/run_data.hpp"

#ifndef CSRO_SOURCE_DIR
#error "CSRO_SOURCE_DIR must name the source tree (configs/ is the config target's folder)"
#endif

namespace csro::fuzz {

using Bytes = std::span<const std::uint8_t>;

inline std::string_view as_text(Bytes in) {
  return {reinterpret_cast<const char*>(in.data()), in.size()};
}

// Runs `f`; a csro::Error is a normal outcome, everything else propagates.
template <class F>
void expect_error_or_success(F&& f) {
  try {
    f();
  } catch (const csro::Error&) {
  }
}

// A per-process scratch file holding one input; removed when the object goes.
class ScratchFile {
 public:
  ScratchFile(const char* tag, Bytes in)
      : path_(dir() / ("csro-fuzz-" + std::to_string(::getpid()) + "-" + tag)) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (f == nullptr || (!in.empty() && std::fwrite(in.data(), 1, in.size(), f) != in.size()) ||
        std::fclose(f) != 0) {
      // the harness, not the engine, failed: stop loudly rather than fuzz nothing
      std::perror(path_.c_str());
      std::abort();
    }
  }
  ~ScratchFile() { ::unlink(path_.c_str()); }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  static std::filesystem::path dir() {
    std::error_code ec;
    if (const char* t = std::getenv("TMPDIR"); t != nullptr && std::filesystem::is_directory(t, ec))
      return t;
    if (std::filesystem::is_directory("/dev/shm", ec)) return "/dev/shm";
    return "/tmp";
  }
  std::filesystem::path path_;
};

// ---- config: load_text, with `#set key=value` comment lines as --set overrides ----------------

// The text is TOML as a config file holds it, named as if it sat in configs/ (so the shipped
// configs' `base = "defaults.toml"` resolves, and the seeds are the shipped files). Lines that
// start with "#set " are TOML comments, so the file still parses; their rest goes through
// parse_override and, when that accepts it, to load_text as an override (at most 8).
inline void config_input(Bytes in) {
  const std::string_view text = as_text(in);
  std::vector<config::Override> overrides;
  for (std::size_t pos = 0; pos < text.size() && overrides.size() < 8;) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    if (line.substr(0, 5) == "#set ")
      expect_error_or_success([&] { overrides.push_back(config::parse_override(line.substr(5))); });
    pos = end + 1;
  }
  expect_error_or_success([&] {
    const config::Config c = config::load_text(
        text, std::filesystem::path(CSRO_SOURCE_DIR) / "configs" / "fuzz.toml", overrides);
    // what a loaded config is used for next: its canonical form and hash must not throw
    (void)config::to_resolved_toml(c);
  });
}

// ---- dataset: read_dataset_info, then load_dataset ---------------------------------------------

// The seeds are point-robot datasets (obs_dim 2, act_dim 2).
inline constexpr std::int32_t kDatasetObsDim = 2;
inline constexpr std::int32_t kDatasetActDim = 2;

inline void dataset_file(Bytes in) {
  const ScratchFile file("dataset.h5", in);
  expect_error_or_success([&] { (void)read_dataset_info(file.path()); });
  bool loaded = false;
  expect_error_or_success([&] {
    (void)load_dataset(file.path(),
                       DatasetExpect{.obs_dim = kDatasetObsDim, .act_dim = kDatasetActDim});
    loaded = true;
  });
  // the ring-buffer path (the last rows only) on inputs that load at all
  if (loaded)
    expect_error_or_success([&] {
      (void)load_dataset(
          file.path(),
          DatasetExpect{.obs_dim = kDatasetObsDim, .act_dim = kDatasetActDim, .max_rows = 3});
    });
}

// The input as a file on disk: the seal (dataset_seal.cpp) refuses every damaged file before
// libhdf5 parses it. With CSRO_FUZZ_RESEAL=1 the input is also tried with its seal rewritten, so
// mutations reach libhdf5 and the reader behind it; that is off in CI, because libhdf5 1.10.8 has
// memory bugs on damaged files that are not ours to fix (regressions/README.md): the seal is what
// keeps them from users.
inline void dataset_input(Bytes in) {
  dataset_file(in);
  static const bool reseal = [] {
    const char* v = std::getenv("CSRO_FUZZ_RESEAL");
    return v != nullptr && std::string_view(v) == "1";
  }();
  if (!reseal || in.size() <= 512) return;
  std::vector<std::uint8_t> sealed(in.begin(), in.end());
  const std::string sha =
      sha256_hex(std::as_bytes(std::span(sealed.data() + 512, sealed.size() - 512)));
  std::string seal =
      "csro dataset seal 1\nsha256 " + sha + "\nbytes " + std::to_string(sealed.size()) + "\n";
  seal.resize(512, '\0');
  std::memcpy(sealed.data(), seal.data(), 512);
  dataset_file(sealed);
}

// ---- checkpoint: Checkpoint::read as is, then parse with the envelope repaired ----------------

// Every section read the ways a loader reads: one string (meta_run.hpp's "files"), scalars, the
// rest as a float array, then finish().
inline void read_sections(const Checkpoint& c) {
  (void)c.has("meta");
  expect_error_or_success([&] { c.require({"meta", "files"}); });
  for (const std::string& name : c.section_names()) {
    expect_error_or_success([&] {
      SectionReader r = c.reader(name);
      (void)r.get_string();
      (void)r.get_string();
      r.finish();
    });
    expect_error_or_success([&] {
      SectionReader r = c.reader(name);
      (void)r.get<std::int64_t>();
      (void)r.get<std::uint32_t>();
      std::vector<float> rest(r.remaining() / sizeof(float));
      r.get_array(std::span<float>(rest));
      r.finish();
    });
  }
}

inline void checkpoint_input(Bytes in) {
  // 1. the file as it is, through the path API (missing, bad magic, truncated, checksum, ...)
  {
    const ScratchFile file("latest.ckpt", in);
    expect_error_or_success([&] { read_sections(Checkpoint::read(file.path())); });
    expect_error_or_success([&] { (void)Checkpoint::read(file.path(), "0123456789abcdef"); });
  }
  // 2. the same bytes with the total length and the checksum made right: a random mutation
  // almost never passes FNV-1a, and what lies behind it (section table, readers) is where a
  // layout bug would hide
  constexpr std::size_t kHeader = 24, kChecksum = 8;
  if (in.size() < kHeader + kChecksum) return;
  std::vector<std::byte> image(in.size());
  std::memcpy(image.data(), in.data(), in.size());
  const std::uint64_t total = image.size();
  std::memcpy(image.data() + 16, &total, sizeof total);
  const std::size_t body = image.size() - kChecksum;
  const std::uint64_t sum = fnv1a64(std::span<const std::byte>(image.data(), body));
  std::memcpy(image.data() + body, &sum, sizeof sum);
  expect_error_or_success([&] { read_sections(Checkpoint::parse(std::move(image), "fuzz.ckpt")); });
}

// ---- report: the readers of a run directory and its collection, picked by the first byte -----

// One target for all the readers rather than one each: they share parse_json, core/csv and the
// member / number helpers, so one corpus lets what is learnt on one file type (JSON structure)
// feed the others, and CI fuzzes one target instead of six in the same time budget. The first
// byte picks the reader (its low three bits: the corpus uses '0'..'5'), the rest is the file:
//   '0' results.json   '1' progress.csv   '2' eval.jsonl   '3' trajectories.jsonl
//   '4' latents.jsonl  '5' collect.csv    (6 and 7 read trajectories.jsonl too)
inline void report_input(Bytes in) {
  if (in.empty()) return;
  const std::string_view text = as_text(in.subspan(1));
  expect_error_or_success([&] {
    switch (in[0] & 7) {
      case 0:
        (void)report::parse_results_json(text, "results.json");
        break;
      case 1:
        (void)report::parse_progress_csv(text, "progress.csv");
        break;
      case 2: {
        std::istringstream s{std::string(text)};
        (void)report::parse_eval_jsonl(s, "eval.jsonl");
        break;
      }
      case 4: {
        std::istringstream s{std::string(text)};
        (void)report::parse_latents_jsonl(s, "latents.jsonl");
        break;
      }
      case 5:
        (void)report::parse_collect_csv(text, "collect.csv");
        break;
      case 6:
        (void)report::parse_profile_json(text, "profile.json");
        break;
      default: {
        std::istringstream s{std::string(text)};
        (void)report::parse_trajectories_jsonl(s, "trajectories.jsonl");
        break;
      }
    }
  });
}

}  // namespace csro::fuzz
