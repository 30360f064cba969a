#!/bin/sh
# Real-time figures of the HIL images (make hil-rt, table in docs/embedded.md): instructions per control step under
# QEMU's -icount shift=0 (virtual time advances 1 ns per instruction, so the board's own timer counts instructions),
# mean and worst case over a run, stack high-water mark (painted stack), static RAM, and the images' sizes.
set -eu
BUILD=${BUILD:-build}
XC=${XC:-build/cross}
ITER=${DP_HIL_ITERATIONS:-1000}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/dacpaint-hil-rt.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
printf '%-6s %-4s %8s %8s %8s %6s %6s %9s %10s %9s\n' target opt text data bss stack ram insn_mean insn_worst insn_byte
for t in m0 m4 rv32; do
  d=$t; [ $t = m0 ] && d=m0plus
  tp=arm-none-eabi-; [ $t = rv32 ] && tp=riscv64-unknown-elf-
  DP_HIL_QEMU_ARGS="-icount shift=0" timeout 300 "$BUILD/bin/paint_sim" --hil qemu:$t --config configs/default.yaml \
    --runs 1 --condition adaptive --iterations "$ITER" --no-render --out "$tmp/$t" 2> "$tmp/$t.err" || {
    cat "$tmp/$t.err" >&2; exit 1; }
  # "N steps, M us mean, W us worst per step (board clock); stack S B, static RAM R B": 1 us = 1000 instructions.
  line=$(grep ' steps, ' "$tmp/$t.err")
  mean=$(echo "$line" | sed 's/.* steps, \([0-9.]*\) us mean, \([0-9.]*\) us worst.*/\1/')
  worst=$(echo "$line" | sed 's/.* steps, \([0-9.]*\) us mean, \([0-9.]*\) us worst.*/\2/')
  stack=$(echo "$line" | sed 's/.*stack \([0-9]*\) B.*/\1/')
  ram=$(echo "$line" | sed 's/.*static RAM \([0-9]*\) B.*/\1/')
  # The per-byte receive, which the step figure leaves out: an instruction trace of a 20-iteration run.
  DP_HIL_MARGIN=5 DP_HIL_QEMU_ARGS="-singlestep -d exec,nochain -D $tmp/$t.trace" timeout 600 "$BUILD/bin/paint_sim" \
    --hil qemu:$t --config configs/default.yaml --runs 1 --condition adaptive --iterations 20 --no-render --quiet \
    --out "$tmp/$t.tr" || exit 1
  addr=$(${tp}nm "$XC/$d-O2/hil.elf" | awk '$3 == "dp_hil_ticks" { print $1 }')
  addr=$(printf '%x' $((0x$addr & ~1)))
  byte=$(python3 scripts/hil_rx_bytes.py "$tmp/$t.trace" "$addr" | awk '{ print $2 }')
  rm -f "$tmp/$t.trace"
  for o in O2 Os; do
    set -- $(${tp}size "$XC/$d-$o/hil.elf" | tail -1)
    if [ $o = O2 ]; then
      printf '%-6s %-4s %8s %8s %8s %6s %6s %9.0f %10.0f %9s\n' $t $o "$1" "$2" "$3" "$stack" "$ram" \
        "$(awk "BEGIN{print $mean * 1000}")" "$(awk "BEGIN{print $worst * 1000}")" "$byte"
    else
      printf '%-6s %-4s %8s %8s %8s\n' $t $o "$1" "$2" "$3"
    fi
  done
done
