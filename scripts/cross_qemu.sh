#!/bin/sh
# Runs one firmware image on its emulated board: cross_qemu.sh TARGET IMAGE.elf [TRACE_FILE].
# The image's semihosting output goes to stderr and its exit status becomes ours; with TRACE_FILE every
# executed instruction is logged there (one "Trace" line each: -singlestep makes one instruction per block,
# nochain sends every block through the logging main loop). A hang is killed after DP_QEMU_TIMEOUT seconds.
set -eu
[ $# -ge 2 ] || { echo "usage: cross_qemu.sh m0plus|m3|m4|m7|rv32 IMAGE.elf [TRACE_FILE]" >&2; exit 2; }
target=$1 elf=$2 trace=${3:-}
[ -f "$elf" ] || { echo "cross_qemu.sh: no image $elf (run make cross-firmware)" >&2; exit 2; }
semi="-nographic -monitor none -serial none -semihosting-config enable=on,target=native"
case $target in
  # Cortex-M0: the MPS2 boards refuse it; the micro:bit's nRF51 is an M0 (16 KiB RAM, given 2 MiB here so that
  # the perception images, linked for 64 KiB, run; the others are linked for 16 KiB and use no more).
  m0plus) set -- qemu-system-arm -M microbit -global nrf51-soc.sram-size=2097152 $semi -device loader,file="$elf" ;;
  m3)     set -- qemu-system-arm -M mps2-an385 -cpu cortex-m3 $semi -device loader,file="$elf",cpu-num=0 ;;
  m4)     set -- qemu-system-arm -M mps2-an386 -cpu cortex-m4 $semi -device loader,file="$elf",cpu-num=0 ;;
  m7)     set -- qemu-system-arm -M mps2-an500 -cpu cortex-m7 $semi -device loader,file="$elf",cpu-num=0 ;;
  # picolibc's semihosting crt0 starts the image at 0x80000000 and exits through semihosting.
  rv32)   set -- qemu-system-riscv32 -M virt -bios none $semi -kernel "$elf" ;;
  *) echo "cross_qemu.sh: unknown target $target" >&2; exit 2 ;;
esac
[ -z "$trace" ] || set -- "$@" -singlestep -d exec,nochain -D "$trace"
exec timeout -k 5 "${DP_QEMU_TIMEOUT:-60}" "$@" </dev/null
