#!/bin/sh
# Installs the Debian 12 packages dacpaint needs, only those missing; as non-root prints the one line to run.
#   deps.sh run    what building and running the programs needs (make, make run, make results)
#   deps.sh test   that and what the tests, benchmarks, cross builds and tools add (every other goal; the default)
set -eu
# A run: the compilers, pkg-config, and the libraries the programs link (Box2D, libyaml, libpng, libmicrohttpd)
# or open (OSMesa, with dlopen at the first picture: its headers at build time).
RUN_PKGS="build-essential pkg-config libbox2d-dev libosmesa6-dev libyaml-dev libpng-dev libmicrohttpd-dev"
# The tests: CUnit and Eigen (the suites and the reference models), the cross toolchains and QEMU (the embedded
# suite, make cross), valgrind (make bench's instruction counts), clang (libFuzzer), SLURM, munge and GNU parallel
# (the sweep engines), Chromium and Selenium (the live page), Python (the package and its pytest suite), and
# locales (the sources localedef builds the comma locale of test_config's locale case from).
TEST_PKGS="libeigen3-dev libcunit1-dev \
gcc-arm-none-eabi libnewlib-arm-none-eabi gcc-riscv64-unknown-elf picolibc-riscv64-unknown-elf \
qemu-system-arm qemu-system-misc valgrind clang libclang-rt-14-dev \
slurm-wlm munge parallel chromium chromium-driver python3-selenium \
python3-cffi python3-numpy python3-dev python3-pytest python3-venv locales"
case ${1:-test} in
run) PKGS=$RUN_PKGS ;;
test) PKGS="$RUN_PKGS $TEST_PKGS" ;;
list-run) echo $RUN_PKGS; exit 0 ;;
list-test) echo $RUN_PKGS $TEST_PKGS; exit 0 ;;
*) echo "usage: scripts/deps.sh [run|test|list-run|list-test]" >&2; exit 2 ;;
esac
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" -ne 0 ]; then
  echo "dacpaint: missing packages; run:" >&2
  echo "  sudo apt-get update && sudo apt-get install -y$missing" >&2
  exit 1
fi
echo "dacpaint: installing$missing" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq $missing >/dev/null
