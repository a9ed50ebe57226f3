#include <cstdio>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>

#include <Eigen/Core>

#include "perf/bench.hpp"
#include "perf/nets.hpp"

namespace csro::perf {
namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  }
  return "unknown";
}

std::string first_line(const char* path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

}  // namespace

MachineInfo machine_info(const std::string& command) {
  MachineInfo m;
  m.cpu = cpu_model();
  m.cores = static_cast<int>(std::thread::hardware_concurrency());
#if defined(__clang__)
  m.compiler = "clang " __clang_version__;
#elif defined(__GNUC__)
  m.compiler = "gcc " __VERSION__;
#else
  m.compiler = "unknown";
#endif
  m.build_type = CSRO_BUILD_TYPE;
  m.kernels_active = std::string(kernels::name(kernels::active().variant));
  for (kernels::Variant v :
       {kernels::Variant::ref, kernels::Variant::avx2, kernels::Variant::avx512}) {
    if (!kernels::available(v)) continue;
    if (!m.kernels_compiled.empty()) m.kernels_compiled += ",";
    m.kernels_compiled += std::string(kernels::name(v));
  }
  m.eigen = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
            std::to_string(EIGEN_MINOR_VERSION);
#if defined(CSRO_PERF_HAVE_OPENMP)
  m.eigen += " (OpenMP)";
#endif
  m.torch = torch_version();
  if (!m.torch.empty()) m.blas = "OpenBLAS (Debian libtorch)";
  char buf[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S %Z", std::localtime(&now));
  m.date = buf;
  m.loadavg = first_line("/proc/loadavg");
  m.command = command;
  return m;
}

}  // namespace csro::perf
