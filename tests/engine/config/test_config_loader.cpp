// The config loader called directly: layering, typed --set, every error class with its
// location, the canonical TOML round trip and the hash.
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <doctest/doctest.h>

#include "engine/config/config.hpp"
#include "engine/core/error.hpp"
#include "engine/core/fnv.hpp"
#include "envs/robots.hpp"

namespace fs = std::filesystem;
using csro::Error;
using csro::ErrorInfo;
namespace cfg = csro::config;

namespace {

const fs::path kConfigs = fs::path(CSRO_SOURCE_DIR) / "configs";
const char* const kPaperConfigs[] = {"point_robot",  "cheetah_vel",        "ant_goal",
                                     "humanoid_dir", "hopper_rand_params", "walker_rand_params"};

// A scratch folder per test case, removed at the end.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("csro-config-" + tag + "-" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = path / name;
    std::ofstream(p) << text;
    return p;
  }
};

// Runs `f`, which must throw csro::Error, and returns its info.
template <class F>
ErrorInfo error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.info();
  }
  FAIL("no csro::Error was thrown");
  return {};
}

std::vector<cfg::Override> sets(std::initializer_list<const char*> texts) {
  std::vector<cfg::Override> out;
  for (const char* t : texts) out.push_back(cfg::parse_override(t));
  return out;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

TEST_SUITE("unit") {
  TEST_CASE("config: the six paper configs load with their spec 6.1 values") {
    for (const char* name : kPaperConfigs) {
      CAPTURE(name);
      const cfg::Config c = cfg::load_file(kConfigs / (std::string(name) + ".toml"));
      CHECK(c.env.name == name);
      CHECK(c.env.n_tasks == 40);
      CHECK(c.env.n_train_tasks == 30);
      CHECK(c.env.n_eval_tasks == 10);
      CHECK(c.data.n_trj == 50);
      CHECK(c.algo.num_evals == 2);
      CHECK(c.algo.np_random_steps == c.algo.num_steps_per_eval / 2);  // t_r = 0.5 E
      CHECK(c.collect.hidden_size == 1024);
      CHECK(c.collect.batch_size == 1024);
      CHECK(c.collect.lr == 1e-4);
      CHECK(c.collect.init_temperature == 0.1);
      CHECK(c.collect.critic_target_update_every == 2);
      CHECK(c.collect.critic_tau == 0.005);
    }
    const cfg::Config point = cfg::load_file(kConfigs / "point_robot.toml");
    CHECK(point.env.backend == "none");
    CHECK(point.env.max_path_length == 20);
    CHECK(point.algo.discount == 0.9);
    CHECK(point.algo.reward_scale == 100.0);
    CHECK_FALSE(point.algo.use_brac);
    CHECK(point.algo.embedding_batch_size == 1024);
    CHECK(point.algo.num_exp_traj_eval == 1);
    CHECK(point.algo.np_random_steps == 200);
    CHECK(point.data.train_epoch == std::vector<std::int64_t>{2200, 5000, 200});
    CHECK(point.collect.total_steps == 5000);
    CHECK(point.collect.seed_steps == 2000);
    CHECK(point.collect.eval_every == 200);

    const cfg::Config ant = cfg::load_file(kConfigs / "ant_goal.toml");
    CHECK(ant.algo.meta_batch == 10);
    CHECK(ant.algo.num_train_steps_per_itr == 2000);
    CHECK(ant.algo.num_steps_per_eval == 800);
    CHECK(ant.algo.club_loss_weight == 50.0);
    CHECK(ant.env.obs_dim == 29);
    CHECK(ant.collect.total_steps == 1'000'000);
    CHECK(ant.collect.seed_steps == 50'000);
    CHECK(ant.collect.eval_every == 50'000);

    const cfg::Config walker = cfg::load_file(kConfigs / "walker_rand_params.toml");
    CHECK(walker.algo.latent_size == 40);
    CHECK(walker.algo.use_next_obs_in_context);
    CHECK(walker.algo.club_use_sa);
    CHECK(walker.algo.alpha_max == 10000.0);
    CHECK(walker.env.randomize_tasks);
    CHECK(walker.data.train_epoch == std::vector<std::int64_t>{50'000, 1'000'000, 50'000});

    const cfg::Config cheetah = cfg::load_file(kConfigs / "cheetah_vel.toml");
    CHECK(cheetah.algo.embedding_batch_size == 100);
    CHECK(cheetah.algo.alpha_init == 50.0);
    CHECK(cheetah.env.backend == "box2d");
    CHECK(cfg::load_file(kConfigs / "humanoid_dir.toml").env.act_dim == 17);
  }

  TEST_CASE("config: configs/defaults.toml states exactly the C++ defaults") {
    const cfg::Config from_file = cfg::load_file(kConfigs / "defaults.toml");
    CHECK(from_file == cfg::defaults());
    CHECK(cfg::to_toml(from_file) == cfg::to_toml(cfg::defaults()));
  }

  TEST_CASE("config: merge order is defaults then base chain then file then --set") {
    TempDir dir("merge");
    dir.write("base.toml", "[algo]\nmeta_batch = 4\nbatch_size = 100\n");
    const fs::path child =
        dir.write("child.toml", "base = \"base.toml\"\n[algo]\nmeta_batch = 6\n");
    const cfg::Config plain = cfg::load_file(child);
    CHECK(plain.algo.meta_batch == 6);                     // the file beats its base
    CHECK(plain.algo.batch_size == 100);                   // the base beats the C++ default
    CHECK(plain.algo.c_iter == cfg::AlgoConfig{}.c_iter);  // untouched: C++ default
    const auto o = sets({"algo.meta_batch=8", "algo.batch_size = 64"});
    const cfg::Config over = cfg::load_file(child, o);
    CHECK(over.algo.meta_batch == 8);  // --set beats the file
    CHECK(over.algo.batch_size == 64);
    // later --set wins over an earlier one
    CHECK(cfg::load_file(child, sets({"algo.meta_batch=8", "algo.meta_batch=9"})).algo.meta_batch ==
          9);
    // the paper configs sit on defaults.toml
    const cfg::Config point = cfg::load_file(kConfigs / "point_robot.toml");
    CHECK(point.algo.c_lr == 1e-4);
    CHECK(point.util.threads == 2);
  }

  TEST_CASE("config: --set values take the type of the key") {
    const fs::path point = kConfigs / "point_robot.toml";
    const cfg::Config c = cfg::load_file(
        point, sets({"algo.use_club=false", "algo.discount=1", "collect.lr=2.5e-4",
                     "env.name=point_robot", "util.out_dir=\"/tmp/a b\"", "data.dir=plain text",
                     "data.train_epoch=[2000, 4000, 400]", "collect.adam_betas=[0.5, 0.75]",
                     "collect.total_steps=5_000", "util.seed=123456789012"}));
    CHECK_FALSE(c.algo.use_club);
    CHECK(c.algo.discount == 1.0);  // an integer is accepted for a float key
    CHECK(c.collect.lr == 2.5e-4);
    CHECK(c.util.out_dir == "/tmp/a b");
    CHECK(c.data.dir == "plain text");
    CHECK(c.data.train_epoch == std::vector<std::int64_t>{2000, 4000, 400});
    CHECK(c.collect.adam_betas == std::vector<double>{0.5, 0.75});
    CHECK(c.collect.total_steps == 5000);
    CHECK(c.util.seed == 123456789012);
    // an explicit t_r replaces the 0.5 E default
    CHECK(cfg::load_file(point, sets({"algo.np_random_steps=50"})).algo.np_random_steps == 50);
  }

  TEST_CASE("config: an unknown key in a file names file line key and the closest key") {
    TempDir dir("unknown");
    const fs::path p = dir.write("bad.toml", "[algo]\nmeta_batch = 8\nmeta_btch = 3\n");
    const ErrorInfo e = error_of([&] { cfg::load_file(p); });
    CHECK(e.file == p.string());
    CHECK(e.line == 3);
    CHECK(e.column == 1);
    CHECK(e.key == "algo.meta_btch");
    CHECK(contains(e.message, "did you mean 'algo.meta_batch'"));
    CHECK(e.exit_code == 2);
    CHECK(contains(csro::format_error(e), p.string() + ":3:1"));

    // the right name in the wrong table
    const fs::path q = dir.write("table.toml", "[algo]\nmax_path_length = 20\n");
    CHECK(contains(error_of([&] { cfg::load_file(q); }).message, "env.max_path_length"));
    // an unknown table
    const fs::path t = dir.write("tbl.toml", "\n[algoo]\nmeta_batch = 8\n");
    const ErrorInfo te = error_of([&] { cfg::load_file(t); });
    CHECK(te.key == "algoo");
    CHECK(te.line == 2);
    CHECK(contains(te.message, "[algo]"));
    // a bare key at the top level
    const fs::path b = dir.write("bare.toml", "meta_batch = 8\n");
    CHECK(contains(error_of([&] { cfg::load_file(b); }).message, "algo.meta_batch"));
  }

  TEST_CASE("config: a wrong type names the expected form and what was found") {
    TempDir dir("type");
    const fs::path p = dir.write("bad.toml", "[algo]\n\nmeta_batch = \"8\"\n");
    const ErrorInfo e = error_of([&] { cfg::load_file(p); });
    CHECK(e.file == p.string());
    CHECK(e.line == 3);
    CHECK(e.column == 14);
    CHECK(e.key == "algo.meta_batch");
    CHECK(e.expected == "integer in [1, 1024]");
    CHECK(e.found == "string \"8\"");
    CHECK(e.exit_code == 2);

    const fs::path f = dir.write("float.toml", "[collect]\ntotal_steps = 1e6\n");
    const ErrorInfo fe = error_of([&] { cfg::load_file(f); });
    CHECK(fe.key == "collect.total_steps");
    CHECK(contains(fe.message, "1_000_000"));  // the hint for integers written as floats

    const fs::path s = dir.write("choice.toml", "[env]\nname = \"bullet\"\n");
    const ErrorInfo se = error_of([&] { cfg::load_file(s); });
    CHECK(contains(se.expected, "\"cheetah_vel\""));
    CHECK(se.found == "\"bullet\"");

    const fs::path t = dir.write("table.toml", "algo = 3\n");
    CHECK(error_of([&] { cfg::load_file(t); }).expected == "a table [algo]");
    const fs::path a = dir.write("arr.toml", "[data]\ntrain_epoch = [1, \"x\", 3]\n");
    const ErrorInfo ae = error_of([&] { cfg::load_file(a); });
    CHECK(ae.key == "data.train_epoch");
    CHECK(contains(ae.message, "element 1"));
  }

  TEST_CASE("config: an out of range value names the range") {
    TempDir dir("range");
    const fs::path p = dir.write("bad.toml", "[algo]\ndiscount = 1.5\n");
    const ErrorInfo e = error_of([&] { cfg::load_file(p); });
    CHECK(e.line == 2);
    CHECK(e.key == "algo.discount");
    CHECK(e.expected == "number in [0, 1]");
    CHECK(e.found == "1.5");
    const fs::path q = dir.write("lr.toml", "[algo]\npolicy_lr = 0.0\n");
    CHECK(error_of([&] { cfg::load_file(q); }).expected == "number in (0, 1]");
    const fs::path n = dir.write("nan.toml", "[algo]\nreward_scale = nan\n");
    CHECK(error_of([&] { cfg::load_file(n); }).key == "algo.reward_scale");
    const fs::path t = dir.write("threads.toml", "[util]\nthreads = 65\n");
    CHECK(error_of([&] { cfg::load_file(t); }).expected == "integer in [1, 64]");
  }

  TEST_CASE("config: a TOML syntax error carries the toml++ line and column") {
    TempDir dir("syntax");
    const fs::path p = dir.write("bad.toml", "[algo]\nmeta_batch = 8\nbatch_size = = 3\n");
    const ErrorInfo e = error_of([&] { cfg::load_file(p); });
    CHECK(e.file == p.string());
    CHECK(e.line == 3);
    CHECK(e.column > 0);
    CHECK(contains(e.message, "TOML syntax error"));
    CHECK(e.exit_code == 2);
  }

  TEST_CASE("config: a missing file or base is named") {
    const ErrorInfo e = error_of([] { cfg::load_file("/nonexistent/csro.toml"); });
    CHECK(e.file == "/nonexistent/csro.toml");
    CHECK(e.found == "no such file");
    CHECK(e.exit_code == 2);

    TempDir dir("base");
    const fs::path child = dir.write("child.toml", "base = \"gone.toml\"\n");
    const ErrorInfo be = error_of([&] { cfg::load_file(child); });
    CHECK(be.file == (dir.path / "gone.toml").string());
    CHECK(contains(be.expected, child.string()));  // which file's 'base' named it

    const fs::path a = dir.write("a.toml", "base = \"b.toml\"\n");
    dir.write("b.toml", "base = \"a.toml\"\n");
    CHECK(contains(error_of([&] { cfg::load_file(a); }).message, "loops"));
    const fs::path self = dir.write("self.toml", "base = \"self.toml\"\n");
    CHECK(contains(error_of([&] { cfg::load_file(self); }).message, "loops"));
  }

  TEST_CASE("config: a bad --set names the key and says it came from --set") {
    const fs::path point = kConfigs / "point_robot.toml";
    const ErrorInfo no_eq = error_of([] { cfg::parse_override("algo.meta_batch"); });
    CHECK(no_eq.key == "algo.meta_batch");
    CHECK(contains(no_eq.message, "--set"));
    CHECK(no_eq.exit_code == 2);
    CHECK(error_of([] { cfg::parse_override("=3"); }).found == "an empty key");

    const ErrorInfo unknown = error_of([&] { cfg::load_file(point, sets({"algo.meta_btch=8"})); });
    CHECK(unknown.file == point.string());
    CHECK(unknown.key == "algo.meta_btch");
    CHECK(contains(unknown.message, "--set algo.meta_btch=8"));
    CHECK(contains(unknown.message, "algo.meta_batch"));
    CHECK(unknown.exit_code == 2);

    const ErrorInfo bad = error_of([&] { cfg::load_file(point, sets({"algo.meta_batch=abc"})); });
    CHECK(bad.key == "algo.meta_batch");
    CHECK(contains(bad.message, "--set"));
    CHECK(bad.expected == "integer in [1, 1024]");
    CHECK(bad.found == "\"abc\"");
    CHECK(error_of([&] { cfg::load_file(point, sets({"algo.use_brac=1"})); }).expected ==
          "true or false");
    CHECK(error_of([&] { cfg::load_file(point, sets({"algo.meta_batch=8 x"})); }).key ==
          "algo.meta_batch");
    CHECK(contains(error_of([&] { cfg::load_file(point, sets({"algo.name=sac"})); }).expected,
                   "\"csro\""));
  }

  TEST_CASE("config: cross-key checks name the key where it was set") {
    TempDir dir("cross");
    const fs::path p = dir.write("mb.toml", "base = \"" + (kConfigs / "point_robot.toml").string() +
                                                "\"\n[algo]\nmeta_batch = 31\n");
    const ErrorInfo e = error_of([&] { cfg::load_file(p); });
    CHECK(e.key == "algo.meta_batch");
    CHECK(e.file == p.string());
    CHECK(e.line == 3);
    // allowed once tasks may repeat
    CHECK(cfg::load_file(p, sets({"algo.mb_replace=true"})).algo.meta_batch == 31);

    const fs::path point = kConfigs / "point_robot.toml";
    CHECK(error_of([&] { cfg::load_file(point, sets({"env.n_eval_tasks=11"})); }).key ==
          "env.n_train_tasks");
    CHECK(error_of([&] { cfg::load_file(point, sets({"algo.np_random_steps=401"})); }).key ==
          "algo.np_random_steps");
    CHECK(error_of([&] { cfg::load_file(point, sets({"data.n_trj=51"})); }).key == "data.n_trj");
    // z first inferred after K * P evaluation steps: at K * P = E no scored episode would use it
    CHECK(error_of([&] { cfg::load_file(point, sets({"algo.num_steps_per_eval=20"})); }).key ==
          "algo.num_exp_traj_eval");
    CHECK(cfg::load_file(point, sets({"algo.num_steps_per_eval=21"})).algo.num_steps_per_eval ==
          21);
    CHECK(error_of([&] {
            cfg::load_file(point, sets({"data.eval_epoch=[2200, 5200, 200]"}));
          }).key == "data.eval_epoch");
    CHECK(error_of([&] {
            cfg::load_file(point, sets({"data.train_epoch=[2200, 2200, 200]"}));
          }).key == "data.train_epoch");
    // closed-form check: a huge range is rejected at once, naming the first unwritten label
    const ErrorInfo huge = error_of(
        [&] { cfg::load_file(point, sets({"data.train_epoch=[2200, 1000000000000, 1]"})); });
    CHECK(contains(huge.message, "checkpoint 2201 "));
    CHECK(contains(error_of([&] {
                     cfg::load_file(point, sets({"data.train_epoch=[1800, 5000, 200]"}));
                   }).message,
                   "checkpoint 1800 "));
    CHECK(contains(error_of([&] {
                     cfg::load_file(point, sets({"data.train_epoch=[2200, 5001, 400]"}));
                   }).message,
                   "checkpoint 5000 "));
    // which backends an env is built for is the env registry's check (the CLI's, see
    // tests/engine/app/test_cli.cpp), not a config rule
    CHECK(cfg::load_file(point, sets({"env.backend=box2d"})).env.backend == "box2d");
  }

  TEST_CASE("config: an unknown env.name is one error naming the key and every known name") {
    TempDir dir("env-name");
    const fs::path p = dir.write("nope.toml", "[env]\nname = \"point-robot\"\n");
    const ErrorInfo e = error_of([&] { cfg::load_file(p); });
    CHECK(e.file == p.string());
    CHECK(e.line == 2);
    CHECK(e.key == "env.name");
    CHECK(e.found == "\"point-robot\"");
    for (const csro::envs::RobotInfo& robot : csro::envs::kRobotInfos) {
      CAPTURE(robot.name);
      std::string quoted(robot.name);  // (not "\"" + name: g++ 12 warns -Wrestrict on that)
      quoted.insert(quoted.begin(), '"');
      quoted.push_back('"');
      CHECK(contains(e.expected, quoted));
    }
    // the same from --set, named as a --set of the file's run
    const fs::path point = kConfigs / "point_robot.toml";
    const ErrorInfo s = error_of([&] { cfg::load_file(point, sets({"env.name=point-robot"})); });
    CHECK(s.file == point.string());
    CHECK(s.key == "env.name");
    CHECK(contains(s.message, "--set env.name=point-robot"));
    CHECK(contains(s.expected, "\"walker_rand_params\""));
  }

  TEST_CASE("config: each paper config's learner keys are its robot's shape") {
    for (const char* name : kPaperConfigs) {
      CAPTURE(name);
      const cfg::Config c = cfg::load_file(kConfigs / (std::string(name) + ".toml"));
      const csro::envs::RobotInfo* robot = csro::envs::find_robot(c.env.name);
      REQUIRE(robot != nullptr);
      CHECK(c.algo.latent_size == robot->latent);
      CHECK(c.algo.use_next_obs_in_context == robot->next_obs_in_context);
    }
  }

  TEST_CASE("config: the resolved TOML reloads to the same config and hash") {
    for (const char* name : kPaperConfigs) {
      CAPTURE(name);
      const cfg::Config c = cfg::load_file(kConfigs / (std::string(name) + ".toml"),
                                           sets({"collect.target_entropy_per_dim=-0.1234567890123",
                                                 "util.out_dir=quote\"and\\slash"}));
      const std::string text = cfg::to_toml(c);
      const cfg::Config back = cfg::load_text(text, "resolved.toml");
      CHECK(back == c);
      CHECK(cfg::hash(back) == cfg::hash(c));
      CHECK(cfg::to_toml(back) == text);
    }
    // every key appears once in the canonical text
    const std::string text = cfg::to_toml(cfg::defaults());
    for (const std::string& key : cfg::all_keys()) {
      const std::string leaf = key.substr(key.find('.') + 1) + " = ";
      CAPTURE(key);
      CHECK(contains(text, "\n" + leaf));
    }
  }

  TEST_CASE("config: the hash follows hashed fields only") {
    CHECK(csro::fnv1a64("") == 0xcbf29ce484222325ull);  // FNV-1a 64 test vectors
    CHECK(csro::fnv1a64("a") == 0xaf63dc4c8601ec8cull);
    const fs::path point = kConfigs / "point_robot.toml";
    const cfg::Config base = cfg::load_file(point);
    const std::string h = cfg::hash_hex(base);
    CHECK(h.size() == 16);
    CHECK(h.find_first_not_of("0123456789abcdef") == std::string::npos);
    CHECK(cfg::hash_hex(cfg::load_file(point)) == h);  // stable
    CHECK(cfg::hash_hex(cfg::load_file(point, sets({"algo.meta_batch=8"}))) != h);
    CHECK(cfg::hash_hex(cfg::load_file(point, sets({"util.seed=1"}))) != h);
    // thread count and output location do not change what a run computes
    CHECK(cfg::hash_hex(
              cfg::load_file(point, sets({"util.threads=7", "util.checkpoint_every=5",
                                          "util.out_dir=elsewhere", "data.dir=/data"}))) == h);
    // a dataset hash ignores the learner's settings
    const std::string_view data_tables[] = {"env", "data", "collect"};
    CHECK(cfg::hash(cfg::load_file(point, sets({"algo.meta_batch=8"})), data_tables) ==
          cfg::hash(base, data_tables));
    CHECK(cfg::hash(cfg::load_file(point, sets({"collect.lr=0.001"})), data_tables) !=
          cfg::hash(base, data_tables));
  }

  TEST_CASE("config: closest_key suggests likely typos only") {
    CHECK(cfg::closest_key("algo.meta_btch") == "algo.meta_batch");
    CHECK(cfg::closest_key("algo.batchsize") == "algo.batch_size");
    CHECK(cfg::closest_key("meta_batch") == "algo.meta_batch");
    CHECK(cfg::closest_key("collect.max_path_length") == "env.max_path_length");
    CHECK(cfg::closest_key("zzzz.qqqq") == "");
    const auto keys = cfg::all_keys();
    CHECK(keys.size() > 80);
    for (std::size_t i = 0; i < keys.size(); ++i)
      for (std::size_t j = i + 1; j < keys.size(); ++j) CHECK(keys[i] != keys[j]);
  }

  TEST_CASE("config: write_resolved writes config.toml atomically beside a run") {
    TempDir dir("resolved");
    const cfg::Config c = cfg::load_file(kConfigs / "hopper_rand_params.toml");
    const fs::path run = dir.path / "run" / "nested";
    const fs::path written = cfg::write_resolved(c, run);
    CHECK(written == run / "config.toml");
    CHECK(cfg::load_file(written) == c);
    std::ifstream in(written);
    std::string first;
    std::getline(in, first);
    CHECK(first == "# csro resolved config, hash " + cfg::hash_hex(c));
    int entries = 0;
    for (const auto& e : fs::directory_iterator(run)) {
      CHECK(e.path().filename() == "config.toml");
      ++entries;
    }
    CHECK(entries == 1);
    // a run directory that cannot exist is a runtime error (exit 1)
    const fs::path file = dir.write("plainfile", "x");
    const ErrorInfo e = error_of([&] { cfg::write_resolved(c, file / "run"); });
    CHECK(e.exit_code == 1);
    CHECK(contains(e.file, "plainfile"));
  }
}
