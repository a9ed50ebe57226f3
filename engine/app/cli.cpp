#include "engine/app/cli.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "engine/core/error.hpp"

namespace csro::app {

int main(int argc, char** argv) {
  CLI::App app{"csro: offline meta-RL with Context Shift Reduction"};
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return 0;
}

}  // namespace csro::app
