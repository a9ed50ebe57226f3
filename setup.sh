#!/usr/bin/env bash
# Installs every Debian package the build needs, configures CMake (Release, warnings on) into
# build/ and builds. Idempotent: packages already present are skipped by apt, and CMake only
# rebuilds what changed.
#
#   ./setup.sh                 install + configure + build
#   ./setup.sh --with-torch    also install libtorch + OpenBLAS for the perf comparison (optional)
#   ./setup.sh --with-qemu     also install qemu-user, to run the build on emulated CPUs (.ci/run)
#   ./setup.sh --with-fuzz     also install clang-14 + libFuzzer, for the fuzz targets (.ci/fuzz)
#   ./setup.sh --with-format   also install clang-format (14), for the style check (.ci/format)
#   ./setup.sh --no-build      install packages only
set -euo pipefail
cd "$(dirname "$0")"

with_torch=0
with_qemu=0
with_fuzz=0
with_format=0
build=1
for arg in "$@"; do
  case "$arg" in
    --with-torch) with_torch=1 ;;
    --with-qemu) with_qemu=1 ;;
    --with-fuzz) with_fuzz=1 ;;
    --with-format) with_format=1 ;;
    --no-build) build=0 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown option '$arg' (expected --with-torch, --with-qemu, --with-fuzz, --with-format, --no-build)" >&2; exit 2 ;;
  esac
done

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libbox2d-dev libode-dev doctest-dev
  libtomlplusplus-dev libcli11-dev libhdf5-dev libfmt-dev nlohmann-json3-dev nettle-dev
  libbenchmark-dev libmujoco-dev gnuplot-nox
  libopenmpi-dev openmpi-bin  # MPI scale-out (optional at build time; CMake's CSRO_WITH_MPI)
)
[ "$with_torch" = 1 ] && packages+=(libtorch-dev libopenblas-dev)
[ "$with_qemu" = 1 ] && packages+=(qemu-user)
[ "$with_fuzz" = 1 ] && packages+=(clang-14 libclang-rt-14-dev)
[ "$with_format" = 1 ] && packages+=(clang-format-14)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  echo "setup.sh: installing ${missing[*]}"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

[ "$build" = 1 ] || exit 0

cmake_args=(-S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release)
[ "${CI:-}" = "true" ] && cmake_args+=(-DCSRO_WARNINGS_AS_ERRORS=ON)
[ -n "${CSRO_SANITIZE:-}" ] && cmake_args+=(-DCSRO_SANITIZE="${CSRO_SANITIZE}")
[ -n "${CSRO_SIMD:-}" ] && cmake_args+=(-DCSRO_SIMD="${CSRO_SIMD}")
cmake "${cmake_args[@]}" >/dev/null
cmake --build build -j "$(nproc)"
