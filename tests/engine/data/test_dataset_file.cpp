// data/dataset_file: the HDF5 dataset file written (write_dataset, DatasetBuilder::write) and
// loaded back, and every kind of bad file the loader refuses by name.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <sys/stat.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include <doctest/doctest.h>
#include <hdf5.h>

#include "engine/core/atomic_file.hpp"
#include "engine/core/error.hpp"
#include "engine/data/dataset.hpp"
#include "engine/data/hash.hpp"
#include "tests/engine/data/dataset_fixture.hpp"
#include "tests/support/error_text.hpp"
#include "tests/support/temp_dir.hpp"

using csro::DatasetBuilder;
using csro::DatasetExpect;
using csro::DatasetInfo;
using csro::TaskBuffer;
using csro::test::catch_error;
using csro::test::kA;
using csro::test::kS;
using csro::test::point_builder;
using csro::test::point_expect;
using csro::test::point_info;
using csro::test::value;

namespace {

// ---- HDF5 surgery: make bad files on purpose ------------------------------------------------

// Rewrites the seal in a dataset's user block (dataset_seal.hpp's documented format) over the bytes
// as they are now, so the surgery below reaches the checks behind the seal.
void reseal(const std::filesystem::path& p) {
  std::string bytes = csro::test::read_bytes(p);
  REQUIRE(bytes.size() > 512);
  const std::string sha =
      csro::sha256_hex(std::as_bytes(std::span(bytes.data() + 512, bytes.size() - 512)));
  std::string seal =
      "csro dataset seal 1\nsha256 " + sha + "\nbytes " + std::to_string(bytes.size()) + "\n";
  seal.resize(512, '\0');
  bytes.replace(0, 512, seal);
  csro::test::write_bytes(p, bytes);
}

// HDF5 surgery on a dataset file, resealed when closed
class H5File {
 public:
  explicit H5File(const std::filesystem::path& p) : path_(p) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    id_ = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(id_ >= 0);
  }
  ~H5File() {
    H5Fclose(id_);
    reseal(path_);
  }
  hid_t id() const { return id_; }

 private:
  std::filesystem::path path_;
  hid_t id_;
};

void delete_key(const std::filesystem::path& p, const char* key) {
  H5File f(p);
  REQUIRE(H5Ldelete(f.id(), key, H5P_DEFAULT) >= 0);
}

// replaces `key` with a new dataset of the given type and shape (mem type = file type)
void replace_key(const std::filesystem::path& p, const char* key, hid_t type, int rank,
                 const hsize_t* dims, const void* data) {
  H5File f(p);
  if (H5Lexists(f.id(), key, H5P_DEFAULT) > 0) REQUIRE(H5Ldelete(f.id(), key, H5P_DEFAULT) >= 0);
  const hid_t space = H5Screate_simple(rank, dims, nullptr);
  const hid_t d = H5Dcreate2(f.id(), key, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(d >= 0);
  REQUIRE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0);
  H5Dclose(d);
  H5Sclose(space);
}

// overwrites one float of an existing float32 dataset in place
void poke_float(const std::filesystem::path& p, const char* key, hsize_t row, hsize_t col,
                float v) {
  H5File f(p);
  const hid_t d = H5Dopen2(f.id(), key, H5P_DEFAULT);
  REQUIRE(d >= 0);
  const hid_t space = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(space);
  const hsize_t start[2] = {row, col};
  const hsize_t count[2] = {1, 1};
  H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hid_t mem = H5Screate_simple(rank, count, nullptr);
  REQUIRE(H5Dwrite(d, H5T_NATIVE_FLOAT, mem, space, H5P_DEFAULT, &v) >= 0);
  H5Sclose(mem);
  H5Sclose(space);
  H5Dclose(d);
}

std::string dataset_type(const std::filesystem::path& p, const char* key) {
  H5File f(p);
  const hid_t d = H5Dopen2(f.id(), key, H5P_DEFAULT);
  const hid_t t = H5Dget_type(d);
  std::string s = H5Tequal(t, H5T_IEEE_F32LE) > 0  ? "f32le"
                  : H5Tequal(t, H5T_STD_U8LE) > 0  ? "u8"
                  : H5Tequal(t, H5T_STD_I32LE) > 0 ? "i32le"
                                                   : "other";
  H5Tclose(t);
  H5Dclose(d);
  return s;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("dataset: round trip of values - flags and attributes") {
    csro::test::TempDir dir("ds-roundtrip");
    const auto path = dir / "task3.h5";
    const DatasetBuilder b = point_builder();
    REQUIRE(b.size() == 12);
    b.write(path);
    CHECK(dir.entries() == std::vector<std::string>{"task3.h5"});  // no "task3.h5.tmp"

    DatasetExpect expect = point_expect();
    expect.config_hash = "cfg-0f1e2d";
    expect.env_name = "point_robot";
    const TaskBuffer buf = csro::load_dataset(path, expect);
    REQUIRE(buf.size() == 12);
    CHECK(buf.obs_dim() == 2);
    CHECK(buf.act_dim() == 2);
    const DatasetInfo& info = buf.info();
    CHECK(info.env_name == "point_robot");
    CHECK(info.task_index == 3);
    CHECK(info.task_params == std::vector<float>{0.5f, 0.8660254f});
    CHECK(info.config_hash == "cfg-0f1e2d");
    CHECK(info.format_version == csro::kDatasetFormatVersion);

    const auto d = buf.arrays();
    for (std::size_t i = 0; i < 12; ++i) {
      CAPTURE(i);
      for (std::size_t j = 0; j < 2; ++j) {
        REQUIRE(d.observations[i * 2 + j] == value(0, i, j));
        REQUIRE(d.actions[i * 2 + j] == value(1, i, j));
        REQUIRE(d.next_observations[i * 2 + j] == value(3, i, j));
      }
      REQUIRE(d.rewards[i] == value(2, i, 0));
    }
    // spec 7.2: terminal on the last transition of every trajectory, time-limit ends included
    const std::vector<std::uint8_t> terminals(d.terminals.begin(), d.terminals.end());
    const std::vector<std::uint8_t> timeouts(d.timeouts.begin(), d.timeouts.end());
    CHECK(terminals == std::vector<std::uint8_t>{0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1});
    CHECK(timeouts == std::vector<std::uint8_t>{0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 1});
    CHECK(d.behavior_step[0] == 2000);
    CHECK(d.behavior_step[5] == 2200);
    CHECK(d.behavior_step[11] == 2400);

    // the D4RL key names with the documented dtypes, readable by h5py
    CHECK(dataset_type(path, "observations") == "f32le");
    CHECK(dataset_type(path, "rewards") == "f32le");
    CHECK(dataset_type(path, "terminals") == "u8");
    CHECK(dataset_type(path, "timeouts") == "u8");
    CHECK(dataset_type(path, "behavior_step") == "i32le");

    const DatasetInfo peek = csro::read_dataset_info(path);
    CHECK(peek.task_index == 3);
    CHECK(peek.obs_dim == 2);
  }

  TEST_CASE("dataset: whole-array writer - empty task params and max_rows keeps the last rows") {
    csro::test::TempDir dir("ds-arrays");
    DatasetInfo info = point_info();
    info.task_params.clear();
    const DatasetBuilder b = point_builder(info);
    csro::write_dataset(dir / "a.h5", info, b.arrays());
    DatasetExpect expect = point_expect();
    expect.max_rows = 5;
    const TaskBuffer buf = csro::load_dataset(dir / "a.h5", expect);
    CHECK(buf.info().task_params.empty());
    REQUIRE(buf.size() == 5);
    // rows 7..11 of the file
    CHECK(buf.arrays().rewards[0] == value(2, 7, 0));
    CHECK(buf.arrays().observations[9] == value(0, 11, 1));
    CHECK(buf.arrays().terminals[4] == 1);
  }

  TEST_CASE("dataset: the same data gives the same file bytes") {
    csro::test::TempDir dir("ds-bytes");
    point_builder().write(dir / "a.h5");
    // HDF5 stamps object headers with the time unless told not to: cross a second boundary
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    point_builder().write(dir / "b.h5");
    CHECK(csro::sha256_file(dir / "a.h5") == csro::sha256_file(dir / "b.h5"));
  }

  TEST_CASE("dataset: missing file and non-HDF5 file") {
    csro::test::TempDir dir("ds-missing");
    const auto missing = dir / "none.h5";
    auto e = catch_error([&] { (void)csro::load_dataset(missing, point_expect()); });
    CAPTURE(e.text);
    CHECK(e.has(missing.string()));
    CHECK(e.has("does not exist"));

    csro::test::write_bytes(dir / "text.h5", std::string(4096, 'x'));
    e = catch_error([&] { (void)csro::load_dataset(dir / "text.h5", point_expect()); });
    CAPTURE(e.text);
    CHECK(e.has("no csro seal"));  // refused before libhdf5 parses it
  }

  TEST_CASE("dataset: a truncated file is refused by name") {
    csro::test::TempDir dir("ds-truncated");
    const auto path = dir / "t.h5";
    point_builder().write(path);
    const std::string bytes = csro::test::read_bytes(path);
    csro::test::write_bytes(path, bytes.substr(0, bytes.size() / 2));
    const auto e = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
    CAPTURE(e.text);
    CHECK(e.thrown);
    CHECK(e.has(path.string()));
    CHECK(e.has("damaged or truncated"));
    // a file truncated and resealed by hand reaches HDF5, which refuses it by name too
    reseal(path);
    const auto h = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
    CAPTURE(h.text);
    CHECK(h.has(path.string()));
    CHECK(h.has("truncated or corrupt"));
  }

  TEST_CASE("dataset: wrong observation width names the key and both widths") {
    csro::test::TempDir dir("ds-width");
    DatasetInfo info = point_info();
    info.obs_dim = 3;
    point_builder(info).write(dir / "w.h5");
    const auto e = catch_error([&] { (void)csro::load_dataset(dir / "w.h5", point_expect()); });
    CAPTURE(e.text);
    CHECK(e.has((dir / "w.h5").string()));
    CHECK(e.has("'observations'"));
    CHECK(e.has("expected 2 columns (obs_dim), found 3"));
  }

  TEST_CASE("dataset: NaN in rewards and inf in observations name the key and the first bad row") {
    csro::test::TempDir dir("ds-nan");
    const auto path = dir / "n.h5";
    point_builder().write(path);
    poke_float(path, "rewards", 7, 0, std::numeric_limits<float>::quiet_NaN());
    poke_float(path, "rewards", 9, 0, std::numeric_limits<float>::quiet_NaN());
    auto e = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
    CAPTURE(e.text);
    CHECK(e.has("'rewards'"));
    CHECK(e.has("non-finite value at row 7"));

    point_builder().write(path);
    poke_float(path, "next_observations", 4, 1, -std::numeric_limits<float>::infinity());
    e = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
    CAPTURE(e.text);
    CHECK(e.has("'next_observations'"));
    CHECK(e.has("row 4, column 1"));
  }

  TEST_CASE("dataset: missing key - length mismatch - wrong dtype - wrong rank") {
    csro::test::TempDir dir("ds-keys");
    const auto path = dir / "k.h5";

    point_builder().write(path);
    delete_key(path, "next_observations");
    auto e = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
    CAPTURE(e.text);
    CHECK(e.has("'next_observations'"));
    CHECK(e.has("missing key"));

    point_builder().write(path);
    {
      const std::vector<float> short_actions(11 * kA, 0.0f);
      const hsize_t dims[2] = {11, kA};
      replace_key(path, "actions", H5T_NATIVE_FLOAT, 2, dims, short_actions.data());
    }
    e = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
    CAPTURE(e.text);
    CHECK(e.has("'actions'"));
    CHECK(e.has("length mismatch"));
    CHECK(e.has("expected 12 rows (as in 'observations'), found 11"));

    point_builder().write(path);
    {
      const std::vector<double> wide(12, 1.0);
      const hsize_t dims[1] = {12};
      replace_key(path, "rewards", H5T_NATIVE_DOUBLE, 1, dims, wide.data());
    }
    e = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
    CAPTURE(e.text);
    CHECK(e.has("'rewards'"));
    CHECK(e.has("wrong dtype"));
    CHECK(e.has("expected float32, found float64"));

    point_builder().write(path);
    {
      const std::vector<float> column(12, 1.0f);
      const hsize_t dims[2] = {12, 1};
      replace_key(path, "rewards", H5T_NATIVE_FLOAT, 2, dims, column.data());
    }
    e = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
    CAPTURE(e.text);
    CHECK(e.has("'rewards'"));
    CHECK(e.has("expected rank 1 (N), found rank 2"));

    point_builder().write(path);
    {
      std::vector<std::uint8_t> flags(12, 0);
      flags[3] = 2;
      flags[11] = 1;
      const hsize_t dims[1] = {12};
      replace_key(path, "terminals", H5T_NATIVE_UINT8, 1, dims, flags.data());
    }
    e = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
    CAPTURE(e.text);
    CHECK(e.has("'terminals'"));
    CHECK(e.has("row 3"));
  }

  TEST_CASE(
      "dataset: an array whose header claims more rows than the file stores is refused before "
      "allocating") {
    // found by fuzz_dataset (tests/fuzz/regressions/dataset/chunked_2g_rows.h5): 2^31 declared
    // rows, no chunk written, and the loader allocated 16 GiB for a 7.8 KiB file
    csro::test::TempDir dir("ds-huge");
    const auto path = dir / "h.h5";
    point_builder().write(path);
    {
      H5File f(path);
      REQUIRE(H5Ldelete(f.id(), "observations", H5P_DEFAULT) >= 0);
      const hsize_t dims[2] = {hsize_t{1} << 31, kS}, chunk[2] = {1024, kS};
      const hid_t space = H5Screate_simple(2, dims, nullptr);
      const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
      H5Pset_chunk(dcpl, 2, chunk);
      const hid_t d =
          H5Dcreate2(f.id(), "observations", H5T_IEEE_F32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
      REQUIRE(d >= 0);
      H5Dclose(d);
      H5Pclose(dcpl);
      H5Sclose(space);
    }
    const auto e = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
    CAPTURE(e.text);
    CHECK(e.has("'observations'"));
    CHECK(e.has("header and its stored bytes disagree"));
    CHECK(e.has("2147483648 x 2 values"));
  }

  TEST_CASE("dataset: config hash and env name mismatches") {
    csro::test::TempDir dir("ds-hash");
    const auto path = dir / "h.h5";
    point_builder().write(path);
    DatasetExpect expect = point_expect();
    expect.config_hash = "cfg-999999";
    auto e = catch_error([&] { (void)csro::load_dataset(path, expect); });
    CAPTURE(e.text);
    CHECK(e.has(path.string()));
    CHECK(e.has("written by config hash cfg-0f1e2d, this run has cfg-999999"));
    expect = point_expect();
    expect.env_name = "cheetah_vel";
    e = catch_error([&] { (void)csro::load_dataset(path, expect); });
    CAPTURE(e.text);
    CHECK(e.has("'env_name'"));
    CHECK(e.has("expected cheetah_vel, found point_robot"));
  }

  TEST_CASE("dataset: attributes written the h5py way are read too") {
    // h5py stores Python ints as int64 and numpy bytes as fixed-length strings
    csro::test::TempDir dir("ds-h5py");
    const auto path = dir / "p.h5";
    point_builder().write(path);
    {
      H5File f(path);
      REQUIRE(H5Adelete(f.id(), "task_index") >= 0);
      REQUIRE(H5Adelete(f.id(), "env_name") >= 0);
      const hid_t scalar = H5Screate(H5S_SCALAR);
      const std::int64_t idx = 17;
      hid_t a = H5Acreate2(f.id(), "task_index", H5T_STD_I64LE, scalar, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, H5T_NATIVE_INT64, &idx);
      H5Aclose(a);
      const hid_t fixed = H5Tcopy(H5T_C_S1);
      H5Tset_size(fixed, 16);
      H5Tset_strpad(fixed, H5T_STR_NULLPAD);
      char name[16] = "point_robot";
      a = H5Acreate2(f.id(), "env_name", fixed, scalar, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, fixed, name);
      H5Aclose(a);
      H5Tclose(fixed);
      H5Sclose(scalar);
    }
    const DatasetInfo info = csro::read_dataset_info(path);
    CHECK(info.task_index == 17);
    CHECK(info.env_name == "point_robot");
    {
      H5File f(path);
      REQUIRE(H5Adelete(f.id(), "obs_dim") >= 0);
    }
    const auto e = catch_error([&] { (void)csro::read_dataset_info(path); });
    CHECK(e.has("'obs_dim'"));
    CHECK(e.has("missing attribute"));
  }

  TEST_CASE("dataset: the writer validates before it writes") {
    csro::test::TempDir dir("ds-validate");
    DatasetBuilder b = point_builder();
    const std::vector<float> obs{0.0f, 0.0f}, act{0.0f, 0.0f};
    const std::vector<float> bad_next{0.0f, std::numeric_limits<float>::quiet_NaN()};
    b.add(obs, act, 0.0f, bad_next, 0);
    // an open trajectory cannot be written
    auto e = catch_error([&] { b.write(dir / "v.h5"); });
    CHECK(e.has("still open"));
    b.end_trajectory(true);
    e = catch_error([&] { b.write(dir / "v.h5"); });
    CAPTURE(e.text);
    CHECK(e.has("'next_observations'"));
    CHECK(e.has("row 12, column 1"));
    CHECK(dir.entries().empty());
    // a wrong-sized transition is refused at add time
    CHECK(catch_error([&] {
            b.add(std::vector<float>{1.0f}, act, 0.0f, obs, 0);
          }).has("'observations'"));
    // arrays whose last transition is not terminal break spec 7.2
    const DatasetBuilder good = point_builder();
    auto arrays = good.arrays();
    std::vector<std::uint8_t> terminals(12, 0);
    terminals[4] = 1;
    terminals[8] = 1;  // row 11 ends the last trajectory but is not marked
    const std::vector<std::uint8_t> timeouts(12, 0);
    arrays.terminals = terminals;
    arrays.timeouts = timeouts;
    e = catch_error([&] { csro::write_dataset(dir / "v.h5", good.info(), arrays); });
    CAPTURE(e.text);
    CHECK(e.has("'terminals'"));
    CHECK(e.has("last transition"));
    CHECK(dir.entries().empty());
  }

  TEST_CASE("dataset: an unwritable destination is a clear error and leaves no partial file") {
    csro::test::TempDir dir("ds-unwritable");
    csro::test::write_bytes(dir / "plain-file", "x");
    const auto path = dir / "plain-file" / "task0.h5";  // parent is a file: fails even as root
    auto e = catch_error([&] { point_builder().write(path); });
    CAPTURE(e.text);
    CHECK(e.thrown);
    CHECK(e.exit_code == 1);
    CHECK(e.has(path.string()));
    CHECK(e.has("cannot create"));
    CHECK(dir.entries() == std::vector<std::string>{"plain-file"});

    const auto no_dir = dir / "missing-dir" / "task0.h5";
    CHECK(catch_error([&] { point_builder().write(no_dir); }).has("cannot create"));
    CHECK(!std::filesystem::exists(dir / "missing-dir"));
    if (::geteuid() != 0) {  // permissions do not bind root
      std::filesystem::create_directory(dir / "ro");
      ::chmod((dir / "ro").c_str(), 0500);
      CHECK(catch_error([&] { point_builder().write(dir / "ro" / "t.h5"); }).exit_code == 1);
      CHECK(std::filesystem::is_empty(dir / "ro"));
      ::chmod((dir / "ro").c_str(), 0700);
    }
  }

  TEST_CASE("dataset: another process's temporary is left alone; the locked clean-up removes it") {
    csro::test::TempDir dir("ds-stale");
    const auto path = dir / "s.h5";
    csro::test::write_bytes(dir / "s.h5.tmp.999999", "half a file from a run that was killed");
    point_builder().write(path);  // its own temporary is s.h5.tmp.<this pid>.<n>
    CHECK(dir.entries() == std::vector<std::string>{"s.h5", "s.h5.tmp.999999"});
    CHECK(csro::remove_stale_temporaries(dir.path()) == 1);
    CHECK(dir.entries() == std::vector<std::string>{"s.h5"});
    CHECK(csro::load_dataset(path, point_expect()).size() == 12);
  }

  TEST_CASE("dataset: one flipped bit in any array or attribute is refused by the checksum") {
    csro::test::TempDir dir("ds-checksum");
    const auto path = dir / "c.h5";
    // the lowest bit of the first element: the value stays finite and in range, so only the
    // checksum can tell (the silent-corruption cases)
    for (const char* key :
         {"observations", "actions", "rewards", "next_observations", "behavior_step"}) {
      CAPTURE(key);
      point_builder().write(path);
      haddr_t offset = HADDR_UNDEF;
      {
        H5File f(path);
        const hid_t d = H5Dopen2(f.id(), key, H5P_DEFAULT);
        offset = H5Dget_offset(d);  // contiguous layout: the raw bytes sit here in the file
        H5Dclose(d);
      }
      REQUIRE(offset != HADDR_UNDEF);
      std::string bytes = csro::test::read_bytes(path);
      bytes[offset] = static_cast<char>(bytes[offset] ^ 0x01);
      csro::test::write_bytes(path, bytes);
      // the seal catches it before HDF5 reads a byte
      const auto sealed = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
      CAPTURE(sealed.text);
      CHECK(sealed.has(path.string()));
      CHECK(sealed.has("'seal'"));
      CHECK(sealed.has("do not match its seal"));
      CHECK(catch_error([&] { (void)csro::read_dataset_info(path); }).has("'seal'"));
      // and a flip made by someone who also rewrote the seal, by the checksum attribute
      reseal(path);
      const auto e = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
      CAPTURE(e.text);
      CHECK(e.thrown);
      CHECK(e.has(path.string()));
      CHECK(e.has("'checksum'"));
      CHECK(e.has("collect this task again"));
    }
    point_builder().write(path);
    {
      H5File f(path);
      REQUIRE(H5Adelete(f.id(), "task_params") >= 0);
      const hsize_t n = 2;
      const float moved[2] = {0.5f, 0.8660255f};  // the goal, one ulp away
      const hid_t space = H5Screate_simple(1, &n, nullptr);
      const hid_t a =
          H5Acreate2(f.id(), "task_params", H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, H5T_NATIVE_FLOAT, moved);
      H5Aclose(a);
      H5Sclose(space);
    }
    CHECK(catch_error([&] { (void)csro::load_dataset(path, point_expect()); }).has("'checksum'"));
    // a file without the attribute (written before checksums) names the version and the fix
    point_builder().write(path);
    {
      H5File f(path);
      REQUIRE(H5Adelete(f.id(), "checksum") >= 0);
      REQUIRE(H5Adelete(f.id(), "format_version") >= 0);
      const hid_t scalar = H5Screate(H5S_SCALAR);
      const std::int32_t v1 = 1;
      const hid_t a =
          H5Acreate2(f.id(), "format_version", H5T_STD_I32LE, scalar, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, H5T_NATIVE_INT32, &v1);
      H5Aclose(a);
      H5Sclose(scalar);
    }
    const auto old = catch_error([&] { (void)csro::load_dataset(path, point_expect()); });
    CAPTURE(old.text);
    CHECK(old.has("'format_version'"));
    CHECK(old.has("collect it again"));
  }
}
