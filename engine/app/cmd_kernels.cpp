// `csro kernels`: which kernel variants this build and CPU can run, and which one is active.
#include <fmt/format.h>

#include "engine/app/commands.hpp"
#include "kernels/kernels.hpp"

namespace csro::app {

void add_kernels_command(CLI::App& root, Globals& globals, std::vector<Command>& out) {
  CLI::App* cmd = root.add_subcommand(
      "kernels",
      "List the kernel variants (compiled in and supported by this CPU) and the active one");
  cmd->fallthrough();
  cmd->footer("Global options: see csro --help; --kernels ref|avx2|avx512 picks the variant");
  out.push_back({cmd, [&globals] {
                   globals.reject_config_options("kernels");
                   namespace k = csro::kernels;
                   const k::Variant all[] = {k::Variant::ref, k::Variant::avx2, k::Variant::avx512};
                   for (const k::Variant v : all)
                     fmt::print("{:<8} {}\n", k::name(v),
                                k::available(v) ? "available" : "not available");
                   fmt::print("active: {}\n", k::name(k::active().variant));
                   return 0;
                 }});
}

}  // namespace csro::app
