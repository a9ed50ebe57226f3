// algo.club_negatives (issue 15): added after runs were pinned, so it enters the config hash only
// when it is not "task" (Hash::unless_default); a bad value is the loader's one error naming the
// file, the key and the expected form.
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <doctest/doctest.h>

#include "engine/config/config.hpp"
#include "engine/core/error.hpp"

namespace fs = std::filesystem;
namespace cfg = csro::config;

namespace {

csro::ErrorInfo error_of(const fs::path& file, const std::vector<cfg::Override>& sets = {}) {
  try {
    cfg::load_file(file, sets);
  } catch (const csro::Error& e) {
    return e.info();
  }
  FAIL("no csro::Error was thrown");
  return {};
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE(
      "config: algo.club_negatives at \"task\" leaves the hash as it was; \"batch\" moves it") {
    const fs::path point = fs::path(CSRO_SOURCE_DIR) / "configs" / "point_robot.toml";
    const cfg::Config base = cfg::load_file(point);
    CHECK(base.algo.club_negatives == "task");
    // config.toml shows the key, the hash text leaves it out at its default
    CHECK(cfg::to_toml(base).find("club_negatives = \"task\"\n") != std::string::npos);
    cfg::Config without = base;
    const std::vector<cfg::Override> sets{cfg::parse_override("algo.club_negatives=batch")};
    const cfg::Config batch = cfg::load_file(point, sets);
    CHECK(batch.algo.club_negatives == "batch");
    CHECK(cfg::hash_hex(batch) != cfg::hash_hex(base));
    without.algo.club_negatives = "batch";
    CHECK(cfg::hash_hex(without) == cfg::hash_hex(batch));
    without.algo.club_negatives = "task";
    CHECK(cfg::hash_hex(without) == cfg::hash_hex(base));
    // a dataset does not depend on it
    const std::string_view data_tables[] = {"env", "data", "collect"};
    CHECK(cfg::hash_hex(batch, data_tables) == cfg::hash_hex(base, data_tables));
    // the resolved TOML of the batch config reloads to it
    const fs::path tmp =
        fs::temp_directory_path() / ("csro-club-negatives-" + std::to_string(::getpid()) + ".toml");
    std::ofstream(tmp) << cfg::to_toml(batch);
    CHECK(cfg::load_file(tmp) == batch);
    fs::remove(tmp);
  }

  TEST_CASE("config: a bad algo.club_negatives names the file, the key and the two choices") {
    const fs::path tmp =
        fs::temp_directory_path() / ("csro-club-neg-bad-" + std::to_string(::getpid()) + ".toml");
    std::ofstream(tmp) << "[algo]\nclub_negatives = \"tasks\"\n";
    const csro::ErrorInfo e = error_of(tmp);
    CHECK(e.file == tmp.string());
    CHECK(e.line == 2);
    CHECK(e.key == "algo.club_negatives");
    CHECK(e.expected == "one of \"task\", \"batch\"");
    CHECK(e.found == "\"tasks\"");
    CHECK(e.exit_code == 2);
    // a wrong type too
    std::ofstream(tmp) << "[algo]\nclub_negatives = 1\n";
    CHECK(error_of(tmp).key == "algo.club_negatives");
    // and from --set, named as a --set of the file's run
    const fs::path point = fs::path(CSRO_SOURCE_DIR) / "configs" / "point_robot.toml";
    const csro::ErrorInfo s = error_of(point, {cfg::parse_override("algo.club_negatives=all")});
    CHECK(s.file == point.string());
    CHECK(s.key == "algo.club_negatives");
    CHECK(s.expected == "one of \"task\", \"batch\"");
    CHECK(s.message.find("--set algo.club_negatives=all") != std::string::npos);
    fs::remove(tmp);
  }
}
