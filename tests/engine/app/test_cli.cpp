// The built `csro` binary, run through the shell: the acceptance examples of the config issue,
// exit codes (0 ok, 2 bad input/usage) and one-line messages.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <doctest/doctest.h>

#include "engine/config/config.hpp"
#include "kernels/kernels.hpp"

namespace fs = std::filesystem;

namespace {

struct Run {
  int code = -1;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `csro <args>` from the source folder (so relative config paths read as in the docs).
Run run_csro(const std::string& args) {
  const fs::path bin = fs::path(CSRO_BINARY_DIR) / "csro";
  REQUIRE_MESSAGE(fs::exists(bin), "build the csro target first: " << bin.string());
  static int counter = 0;
  const fs::path tmp = fs::temp_directory_path() /
                       ("csro-cli-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  const std::string cmd = "cd '" + std::string(CSRO_SOURCE_DIR) + "' && '" + bin.string() + "' " +
                          args + " >'" + tmp.string() + ".out' 2>'" + tmp.string() + ".err'";
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(tmp.string() + ".out");
  r.err = slurp(tmp.string() + ".err");
  fs::remove(tmp.string() + ".out");
  fs::remove(tmp.string() + ".err");
  return r;
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// An error is one line on stderr and nothing on stdout.
void check_one_line_error(const Run& r) {
  CHECK(r.out.empty());
  CHECK(r.err.rfind("csro: error: ", 0) == 0);
  CHECK(r.err.find('\n') == r.err.size() - 1);
}

}  // namespace

TEST_SUITE("integration") {
  TEST_CASE("cli: config show prints the merged config with the --set applied") {
    const Run r = run_csro("config show configs/point_robot.toml --set algo.meta_batch=8");
    REQUIRE(r.code == 0);
    CHECK(r.err.empty());
    CHECK(has(r.out, "\n[algo]\n"));
    CHECK(has(r.out, "\nmeta_batch = 8\n"));
    CHECK(has(r.out, "\nmax_path_length = 20\n"));
    // the printed TOML is the resolved config itself
    const std::vector<csro::config::Override> o{csro::config::parse_override("algo.meta_batch=8")};
    const csro::config::Config expected =
        csro::config::load_file(fs::path(CSRO_SOURCE_DIR) / "configs/point_robot.toml", o);
    CHECK(csro::config::load_text(r.out, "shown.toml") == expected);
    CHECK(has(r.out, csro::config::hash_hex(expected)));
    // global options go before or after the subcommand and land in [util]
    const Run g =
        run_csro("--threads 3 config show configs/point_robot.toml --seed 9 --out /tmp/run7");
    REQUIRE(g.code == 0);
    CHECK(has(g.out, "\nthreads = 3\n"));
    CHECK(has(g.out, "\nseed = 9\n"));
    CHECK(has(g.out, "\nout_dir = \"/tmp/run7\"\n"));
  }

  TEST_CASE("cli: a mistyped --set key exits 2 naming the key the file and the fix") {
    const Run r = run_csro("config show configs/point_robot.toml --set algo.meta_btch=8");
    CHECK(r.code == 2);
    check_one_line_error(r);
    CHECK(has(r.err, "algo.meta_btch"));
    CHECK(has(r.err, "configs/point_robot.toml"));
    CHECK(has(r.err, "did you mean 'algo.meta_batch'"));
    CHECK(has(r.err, "--set"));
  }

  TEST_CASE("cli: bad input and usage errors exit 2 with one line") {
    const char* const cases[] = {
        "frobnicate",
        "--no-such-flag kernels",
        "config",
        "config show",
        "config show configs/missing.toml",
        "config show configs/point_robot.toml --set algo.meta_batch",
        "config show configs/point_robot.toml --set algo.meta_batch=eight",
        "config show configs/point_robot.toml --set algo.meta_batch=0",
        "config show configs/point_robot.toml --set algo.num_iterations=0",
        "--threads 0 kernels",
        "--threads 65 kernels",
        "--kernels sse9 kernels",
        "kernels --set algo.meta_batch=8",
        "config show /dev/zero",  // would read forever without the cap
        "run /dev/zero",
        "config show configs",  // a directory is not an empty config
        "--seed -1 config show configs/point_robot.toml",
        "config show configs/point_robot.toml --set data.dir=configs/point_robot.toml",
        ""};
    for (const char* args : cases) {
      CAPTURE(args);
      const Run r = run_csro(args);
      CHECK(r.code == 2);
      check_one_line_error(r);
    }
    CHECK(has(run_csro("frobnicate").err, "unknown subcommand 'frobnicate'"));
    CHECK(has(run_csro("config show configs/missing.toml").err, "configs/missing.toml"));
    CHECK(has(run_csro("--kernels sse9 kernels").err, "sse9"));
    CHECK(has(run_csro("run /dev/zero").err,
              "/dev/zero: expected a TOML config file, found not a regular file"));
    CHECK(has(run_csro("config show configs").err, "found a directory"));
    // a seed below 0 says what a seed is, not CLI11's range of doubles in 300 digits
    const Run seed = run_csro("--seed -1 config show configs/point_robot.toml");
    CHECK(has(seed.err, "--seed"));
    CHECK(has(seed.err, "an integer >= 0, found -1"));
    CHECK(seed.err.size() < 200);
    // data.dir naming a file is named as data.dir, before anything is made
    const Run dd =
        run_csro("config show configs/point_robot.toml --set data.dir=configs/point_robot.toml");
    CHECK(has(dd.err, "data.dir"));
    CHECK(has(dd.err, "not a directory"));
    // config show validates as run does: an empty file resolves to no env at all
    const std::filesystem::path empty =
        std::filesystem::path(CSRO_BINARY_DIR) / "test-tmp" / "empty.toml";
    std::filesystem::create_directories(empty.parent_path());
    { std::ofstream(empty) << ""; }
    const Run e = run_csro("config show " + empty.string());
    CHECK(e.code == 2);
    CHECK(has(e.err, "env.name"));
    check_one_line_error(e);
    // an unknown env names the key and the known names; a backend the env is not built for
    // (the registry's check, no longer a config rule) names the backends it is built for
    const Run n = run_csro("config show configs/point_robot.toml --set env.name=point-robot");
    CHECK(n.code == 2);
    CHECK(has(n.err, "env.name"));
    CHECK(has(n.err, "\"cheetah_vel\""));
    check_one_line_error(n);
    const Run b = run_csro("config show configs/point_robot.toml --set env.backend=box2d");
    CHECK(b.code == 2);
    CHECK(has(b.err, "env.backend"));
    CHECK(has(b.err, "\"none\""));
    check_one_line_error(b);
    // and the compiled sizes, which only run checked before
    const Run w = run_csro("config show configs/point_robot.toml --set collect.hidden_size=64");
    CHECK(w.code == 2);
    CHECK(has(w.err, "collect.hidden_size"));
  }

  TEST_CASE("cli: --help exits 0 on every level") {
    for (const char* args : {"--help", "config --help", "config show --help", "kernels --help"}) {
      CAPTURE(args);
      const Run r = run_csro(args);
      CHECK(r.code == 0);
      CHECK(has(r.out, "Usage"));
    }
  }

  TEST_CASE("cli: kernels lists the variants and --kernels selects one") {
    const Run r = run_csro("kernels");
    REQUIRE(r.code == 0);
    CHECK(has(r.out, "ref "));
    CHECK(has(r.out, "active: "));
    const Run ref = run_csro("--kernels ref kernels");
    REQUIRE(ref.code == 0);
    CHECK(has(ref.out, "active: ref\n"));
    namespace k = csro::kernels;
    for (const k::Variant v : {k::Variant::avx2, k::Variant::avx512}) {
      const std::string name(k::name(v));
      const Run s = run_csro("--kernels " + name + " kernels");
      if (k::available(v)) {
        CHECK(s.code == 0);
        CHECK(has(s.out, "active: " + name + "\n"));
      } else {
        CHECK(s.code == 2);
        check_one_line_error(s);
        CHECK(has(s.err, name));
      }
    }
  }
}
