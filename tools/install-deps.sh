#!/usr/bin/env bash
# Install softgrasp's system dependencies from Debian packages, idempotently.
#   install-deps.sh demo   what `make demo` and `make hand` build and run: the compiler, the
#                          host libraries, LCM, iproute2 (the HIL's network namespace) and
#                          matplotlib (its plots); no test, firmware-cross, fuzzing, Java,
#                          browser or PyPI packages
#   install-deps.sh        (or `all`) everything `make test` needs: the above, then the rest
#                          and the PyPI packages Debian lacks (tools/install-pydeps.sh)
# Skips every package already installed; runs `apt-get update` once, and only when something
# must be installed. Used by `make deps-demo` / `make deps`.
set -euo pipefail
profile=${1:-all}
case "$profile" in demo|all) ;; *) echo "install-deps.sh: expected demo or all, got '$profile'" >&2; exit 2 ;; esac

DEMO_PKGS=(
  # build
  build-essential cmake pkg-config
  # host numerics: linear algebra, NLP solver (Ipopt with MUMPS)
  libeigen3-dev coinor-libipopt-dev
  # host I/O: YAML+JSON input (yaml-cpp), JSON output (nlohmann), command line (CLI11)
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  # host <-> hand communication (LCM, lcm-logger), the flasher's serial ports
  liblcm-dev liblcm-bin libserialport-dev
  # CMocka: the build configures the suites with the rest (about 100 kB)
  libcmocka-dev
  # triangle meshes (OBJ, STL, PLY) for scanned objects (host/softgrasp/mesh)
  libassimp-dev
  # network namespaces: the HIL keeps LCM's multicast inside one
  iproute2
  # PNG plots (tools/plot_csv.py, run with Debian's /usr/bin/python3)
  python3-matplotlib
)
TEST_PKGS=(
  # candump/cansend for the CAN tools' comparison tests
  can-utils
  # firmware cross toolchain and emulator; libFuzzer for `make fuzz` (clang-14's runtime)
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm clang-14 libclang-rt-14-dev
  # the Python package (python/): pybind11, Debian's Python headers and numpy, pytest, venv;
  # pip, setuptools and wheel for `pip install ./python` (its test builds without isolation)
  pybind11-dev python3-dev python3-numpy python3-pytest python3-venv python3-setuptools python3-wheel python3-pip
  # the suite reads the YAML examples into dicts
  python3-yaml
  # tools/lcm-spy.sh: LCM's Java library (lcm.jar, lcm.spy), the spy's charts (jchart2d), and
  # the JDK that builds the types' jar (javac, jar; the test of the spy's class path needs them)
  liblcm-java libjchart2d-java default-jdk-headless
  # headless browser: tests/host/io/test_plan_view renders the --view page and checks it drew
  chromium
)
PKGS=("${DEMO_PKGS[@]}")
[ "$profile" = all ] && PKGS+=("${TEST_PKGS[@]}")

pydeps() {
  [ "$profile" = all ] && bash "$(dirname "${BASH_SOURCE[0]}")/install-pydeps.sh"
  return 0
}

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "deps ($profile): all ${#PKGS[@]} packages present"
  pydeps
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "deps ($profile): missing packages: ${missing[*]}" >&2
  echo "deps: run 'make deps' as root (or: sudo apt-get install ${missing[*]})" >&2
  exit 2
fi

echo "deps ($profile): installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
pydeps
