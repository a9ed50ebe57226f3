// The [corro] table: keys added after other learners' runs were pinned enter the config hash only
// when they differ from their defaults (Hash::unless_default).
#include <string>

#include <doctest/doctest.h>

#include "engine/config/config.hpp"

namespace cfg = csro::config;

TEST_SUITE("unit") {
  TEST_CASE(
      "config: [corro] keys at their defaults leave the hash as it was; a changed one moves it") {
    const std::string point = std::string(CSRO_SOURCE_DIR) + "/configs/point_robot.toml";
    const cfg::Config base = cfg::load_file(point);
    // the hash text holds no [corro] block at the defaults, the config.toml text does
    CHECK(cfg::to_toml(base).find("[corro]") != std::string::npos);
    cfg::Config changed = base;
    changed.corro.nce_negatives = 8;
    CHECK(cfg::hash_hex(changed) != cfg::hash_hex(base));
    changed.corro.nce_negatives = base.corro.nce_negatives;
    CHECK(cfg::hash_hex(changed) == cfg::hash_hex(base));
    // an ordinary key still moves it
    changed.algo.meta_batch = 8;
    CHECK(cfg::hash_hex(changed) != cfg::hash_hex(base));
  }
}
