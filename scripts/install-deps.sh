#!/usr/bin/env bash
# Installs, from Debian's archive, every package needed to build, test and run gainsched.
# Idempotent: when everything is present it prints nothing and touches nothing.
#
#   scripts/install-deps.sh          what the build and the tests need (gcc)
#   scripts/install-deps.sh --fuzz       that, and clang with its libFuzzer runtime (scripts/fuzz.sh)
#   scripts/install-deps.sh --examples   that, and what only examples/python needs: PyTorch
#                                        (python3-torch and the ~160 packages it pulls in) for the
#                                        policy-training example, matplotlib for the figure
#
# GAINSCHED_FUZZ_DEPS=1 in the environment does what --fuzz does. Options combine.
set -euo pipefail

fuzz=${GAINSCHED_FUZZ_DEPS:-0}
examples=0
for arg in "$@"; do
  case "${arg}" in
    --fuzz) fuzz=1 ;;
    --examples) examples=1 ;;
    *)
      echo "install-deps.sh: unknown argument '${arg}' (expected --fuzz or --examples)" >&2
      exit 2
      ;;
  esac
done

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libsundials-dev libyaml-cpp-dev libboost-dev libboost-filesystem-dev
  libcli11-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libpagmo-dev gnuplot-nox clang-format time bc libopenmpi-dev openmpi-bin
  python3 python3-yaml
  # NMPC and the optimal bound (plugins/nmpc), FMU plants (plants/fmu), the Python module (python/).
  coinor-libipopt-dev libpugixml-dev libzip-dev
  pybind11-dev python3-dev python3-numpy python3-pytest
)
# libtsan (scripts/test.sh --tsan) comes with gcc: libgcc-12-dev, a dependency of build-essential.
if [[ "${fuzz}" == 1 ]]; then
  packages+=(clang libclang-rt-14-dev)
fi
if [[ "${examples}" == 1 ]]; then
  packages+=(python3-torch python3-matplotlib)
fi

missing=()
for package in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Abbrev}' "${package}" 2>/dev/null || true)
  if [[ "${status}" != ii* ]]; then
    missing+=("${package}")
  fi
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
  echo "install-deps.sh: missing packages ${missing[*]}, and apt-get is not available" >&2
  exit 1
fi

sudo=()
if ((EUID != 0)); then
  if ! command -v sudo >/dev/null 2>&1; then
    echo "install-deps.sh: missing packages ${missing[*]}; run as root or install sudo" >&2
    exit 1
  fi
  sudo=(sudo)
fi

echo "install-deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
"${sudo[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y -qq -o Dpkg::Use-Pty=0 --no-install-recommends "${missing[@]}"
echo "install-deps.sh: done"
