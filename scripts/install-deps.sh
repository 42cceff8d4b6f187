#!/usr/bin/env bash
# Installs, from Debian 12's packages, whatever quadforce needs to build and test and is not
# installed yet. Safe to run again: it does nothing when everything is there.
#   scripts/install-deps.sh         what the build, `make test` and `make demo` need
#   scripts/install-deps.sh slurm   that, plus a SLURM controller, daemon and clients for
#                                   `make test-slurm` (tests/slurm/run-slurm-test.sh)
set -euo pipefail

packages=(
  cmake g++ make            # build
  libeigen3-dev             # core math
  libyaml-cpp-dev           # scenario files
  libfmt-dev                # number and text formatting
  nlohmann-json3-dev        # summary.json
  libcli11-dev              # command line
  libnlopt-cxx-dev          # `quadforce tune`: NLopt's derivative-free optimisers (COBYLA, ISRES)
  libmuparser-dev           # `quadforce tune`: the objective and constraint expressions
  zlib1g-dev                # CRC-32 of a sweep's results.csv in sweep.yaml (sweep-merge, --resume)
  libgtest-dev libgmock-dev # tests
  libbenchmark-dev          # bench/ (Google Benchmark)
  python3-matplotlib        # `quadforce plot` (figures; brings numpy), for /usr/bin/python3
  pybind11-dev              # the Python module `quadforce` (python/bindings): C++ <-> Python bindings
  python3-dev               #   Python.h and the extension suffix of /usr/bin/python3, to build it
  python3-numpy             #   trajectories as numpy structured arrays (its headers and module)
  python3-pytest            #   tests/python, the module's test suite (ctest runs it)
  clang-14                  # make test-sanitize / test-fuzz: clang's UBSan has float-cast-overflow
  libclang-rt-14-dev        #   and libFuzzer: the sanitizer and libFuzzer runtimes (not a dependency)
  llvm-14                   #   llvm-symbolizer, for file:line in sanitizer reports
  chromium                  # tests/viewer: `quadforce view`'s page loaded in a real browser, headless
)

for group in "$@"; do
  case "$group" in
    slurm)
      # `make test-slurm` runs docs/sweeps.md's job array on a real one-node SLURM:
      # slurm-wlm brings slurmctld, slurmd and the clients (sbatch, squeue, scontrol, scancel);
      # munge is its authentication daemon (a dependency; named because the test starts it).
      packages+=(slurm-wlm munge)
      ;;
    *)
      echo "install-deps: unknown group '$group' (expected: slurm, or none)" >&2
      exit 1
      ;;
  esac
done

# node and npm: the build bundles the viewer's JavaScript (viewer/: three.js and uPlot, installed by
# npm from viewer/package-lock.json); the MCAP read-back test (tests/mcap) runs npm's @mcap/core,
# an MCAP reader independent of quadforce's writer; the viewer test (tests/viewer) drives
# Chromium with playwright-core. Debian's nodejs and
# npm, unless a node and npm are already on PATH (NodeSource's nodejs carries its own npm and
# conflicts with Debian's npm package).
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    sudo_cmd=(sudo)
  else
    echo "install-deps: not root and no sudo; install these first: ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
