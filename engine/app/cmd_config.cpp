// `csro config show <file> [--set key=value ...]`: the resolved config as TOML, once it has passed
// every check `csro run` makes.
#include <cstdio>
#include <utility>

#include "engine/app/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/pipeline/commands.hpp"

namespace csro::app {

void add_config_command(CLI::App& root, Globals& globals, std::vector<Command>& out) {
  CLI::App* config = root.add_subcommand("config", "Inspect configuration files");
  config->require_subcommand(1);
  config->fallthrough();

  CLI::App* show = config->add_subcommand(
      "show", "Print the resolved config (defaults < base chain < file < --set) as TOML");
  show->fallthrough();
  show->footer("Global options (--set, --threads, --seed, --out, --kernels): see csro --help");
  auto file = std::make_shared<std::string>();
  show->add_option("file", *file, "config file, e.g. configs/point_robot.toml")->required();
  out.push_back({show, [&globals, file] {
                   const config::Config cfg = globals.resolve_config(*file);
                   pipeline::check_runnable(cfg, *file);  // a config it prints is one that runs
                   const std::string text = config::to_resolved_toml(cfg);
                   if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() ||
                       std::fflush(stdout) != 0) {
                     ErrorInfo info;
                     info.file = "<stdout>";
                     info.message = "cannot write the config";
                     info.exit_code = 1;
                     throw Error(std::move(info));
                   }
                   return 0;
                 }});
}

}  // namespace csro::app
