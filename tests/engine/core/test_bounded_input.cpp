// Reading input the engine did not write: read_text_file refuses what is not a regular file or is
// too large, parse_json refuses deep nesting and bad numbers, each with one error naming the file.
#include <filesystem>
#include <fstream>
#include <string>

#include <doctest/doctest.h>

#include "engine/core/error.hpp"
#include "engine/core/json_text.hpp"
#include "engine/core/text_file.hpp"
#include "tests/support/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

// the error's one-line text, or "" when `f` does not throw csro::Error
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const csro::Error& e) {
    return csro::format_error(e.info());
  }
  return "";
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE(
      "read_text_file: a regular file within the cap is read whole; anything else is refused by "
      "name") {
    csro::test::TempDir dir("bounded");
    const fs::path f = dir.path() / "a.toml";
    { std::ofstream(f) << "x = 1\n"; }
    CHECK(csro::read_text_file(f, 6, "a config") == "x = 1\n");

    const std::string too_big = error_of([&] { csro::read_text_file(f, 5, "a config"); });
    CHECK(too_big.find("a.toml") != std::string::npos);
    CHECK(too_big.find("at most 5 bytes") != std::string::npos);
    CHECK(too_big.find("6 bytes") != std::string::npos);

    const std::string directory =
        error_of([&] { csro::read_text_file(dir.path(), 1 << 20, "a config"); });
    CHECK(directory.find("a directory") != std::string::npos);
    // a character device never ends: refused before reading
    const std::string device =
        error_of([] { csro::read_text_file("/dev/zero", 1 << 20, "a config"); });
    CHECK(device.find("/dev/zero") != std::string::npos);
    CHECK(device.find("not a regular file") != std::string::npos);
    const std::string missing =
        error_of([&] { csro::read_text_file(dir.path() / "none", 10, "a config"); });
    CHECK(missing.find("no such file") != std::string::npos);
  }

  TEST_CASE("parse_json: nesting past the cap, syntax and range errors name the file and line") {
    CHECK(csro::parse_json(R"({"a": [1, {"b": "[[[["}]})", "f.json")["a"][0] == 1);
    // brackets inside strings do not count towards the depth
    const std::string deep_ok =
        std::string(csro::kMaxJsonDepth, '[') + std::string(csro::kMaxJsonDepth, ']');
    CHECK(csro::parse_json(deep_ok, "f.json").is_array());

    const std::string too_deep =
        error_of([] { csro::parse_json(std::string(200000, '['), "r.json"); });
    CHECK(too_deep.find("r.json") != std::string::npos);
    CHECK(too_deep.find("nested at most") != std::string::npos);
    const std::string one_more =
        std::string(csro::kMaxJsonDepth + 1, '[') + std::string(csro::kMaxJsonDepth + 1, ']');
    CHECK_FALSE(error_of([&] { csro::parse_json(one_more, "r.json"); }).empty());

    const std::string overflow =
        error_of([] { csro::parse_json(R"({"np_online": 1e999})", "e.jsonl", 7); });
    CHECK(overflow.find("e.jsonl:7") != std::string::npos);
    CHECK(overflow.find("not valid JSON") != std::string::npos);
    CHECK(error_of([] { csro::parse_json("{", "x.json"); }).find("x.json") != std::string::npos);
  }
}
