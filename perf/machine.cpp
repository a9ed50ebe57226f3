#include <algorithm>
#include <cctype>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <dlfcn.h>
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

// `name` as the object providing sgemm_ sees it: defined by that object or by one of its
// dependencies (Debian's OpenBLAS libblas.so.3 is a thin wrapper whose sgemm_ calls into
// libopenblas.so.0), not by an unrelated object elsewhere in the process; nullptr when absent
void* symbol_of(const char* name, const char* object, const void* base) {
  void* handle = dlopen(object, RTLD_LAZY | RTLD_NOLOAD);  // already loaded: no new load
  if (handle != nullptr) {
    void* sym = dlsym(handle, name);  // the object's own dependency tree
    dlclose(handle);
    return sym;
  }
  // not reopenable by that name (the main program): only the object itself
  void* sym = dlsym(RTLD_DEFAULT, name);
  Dl_info info{};
  if (sym != nullptr && (dladdr(sym, &info) == 0 || info.dli_fbase != base)) sym = nullptr;
  return sym;
}

template <class Fn>
Fn as_function(void* sym) {
  return reinterpret_cast<Fn>(sym);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

}  // namespace

BlasInfo loaded_blas() {
  BlasInfo b;
  void* sgemm = dlsym(RTLD_DEFAULT, "sgemm_");
  Dl_info info{};
  if (sgemm == nullptr || dladdr(sgemm, &info) == 0 || info.dli_fname == nullptr) {
    b.library = "none: no sgemm_ in the process (libtorch multiplies without a BLAS)";
    return b;
  }
  b.path = info.dli_fname;
  char real[PATH_MAX];
  b.real_path = realpath(info.dli_fname, real) != nullptr ? std::string(real) : b.path;
  const char* object = info.dli_fname;
  const void* base = info.dli_fbase;
  if (void* f = symbol_of("openblas_get_config", object, base)) {
    // "OpenBLAS 0.3.21 DYNAMIC_ARCH ... Haswell MAX_THREADS=64": version, build, chosen core
    const char* config = as_function<char* (*)()>(f)();
    b.library = trimmed(config != nullptr ? config : "");
    if (b.library.rfind("OpenBLAS", 0) != 0) b.library = "OpenBLAS (" + b.library + ")";
    b.optimised = true;
    return b;
  }
  if (void* f = symbol_of("mkl_get_version_string", object, base)) {
    char version[256] = {};
    as_function<void (*)(char*, int)>(f)(version, static_cast<int>(sizeof version) - 1);
    b.library = "Intel MKL (" + trimmed(version) + ")";
    b.optimised = true;
    return b;
  }
  if (void* f = symbol_of("bli_info_get_version_str", object, base)) {
    const char* version = as_function<const char* (*)()>(f)();
    b.library = "BLIS " + std::string(version != nullptr ? version : "");
    b.optimised = true;
    return b;
  }
  // no vendor entry point: tell by the file (Debian's alternatives keep each BLAS in its own
  // directory: blas/ is netlib's, openblas-*/, blis-*/, atlas/)
  const std::string p = lower(b.real_path) + " " + lower(b.path);
  const std::string file = lower(b.real_path.substr(b.real_path.find_last_of('/') + 1));
  if (p.find("openblas") != std::string::npos) {
    b.library = "OpenBLAS";
    b.optimised = true;
  } else if (p.find("mkl") != std::string::npos) {
    b.library = "Intel MKL";
    b.optimised = true;
  } else if (p.find("blis") != std::string::npos) {
    b.library = "BLIS";
    b.optimised = true;
  } else if (p.find("atlas") != std::string::npos) {
    b.library = "ATLAS";
    b.optimised = true;
  } else if (file.rfind("libblas.so", 0) == 0 || file.rfind("librefblas", 0) == 0) {
    // a plain libblas.so with none of the optimised BLASes' entry points: netlib's (Debian's
    // libblas3 package, /usr/lib/<triplet>/blas/libblas.so.3.*)
    b.library = "reference BLAS (netlib)";
    b.optimised = false;
  } else {
    b.library = "unidentified (" + b.real_path + ")";
  }
  return b;
}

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
  if (!m.torch.empty()) {
    // libtorch is linked, so its BLAS is loaded by now: ask the process which one it got
    const BlasInfo b = loaded_blas();
    const std::string file = b.path.substr(b.path.find_last_of('/') + 1);
    if (b.optimised == false)
      m.torch_ratio_note = "libtorch ran on the reference BLAS (" + file +
                           "): not a fair baseline; install libopenblas (./setup.sh --with-torch)";
    else if (b.path.empty())
      m.torch_ratio_note =
          "no BLAS provides sgemm_ in this process: libtorch multiplied with its "
          "own kernels, check them before reading the torch ratios";
    else if (!b.optimised.has_value())
      m.torch_ratio_note = "libtorch's BLAS (" + b.real_path +
                           ") is not one we know to be optimised: check it before reading the "
                           "torch ratios (./setup.sh --with-torch installs libopenblas)";
    m.torch_blas = b;
  }
  char buf[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S %Z", std::localtime(&now));
  m.date = buf;
  m.loadavg = first_line("/proc/loadavg");
  m.command = command;
  return m;
}

}  // namespace csro::perf
