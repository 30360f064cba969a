#!/bin/sh
# Executed instructions per step on each emulated target (make bench): every line of build/cross/bench/manifest
# names a target, a level, a mode (ctrl: dp_ctrl_step, cereb: dp_cereb_step, f32: the float32 cerebellum,
# context: dp_ctrl_step with the contextual layer; skin: dp_skin_decode; vision: dp_vision_step on a 160 x 120
# frame, from build/cross/bench/manifest-vision) and two run lengths; both images run under QEMU with one
# "Trace" line per executed instruction (scripts/cross_qemu.sh), and the difference of the counts over the
# difference of the lengths is one step's cost (start-up, the recording of the inputs and the output cancel).
# Per basis: divided by the 50 bases.
set -eu
XC=build/cross
manifest=${1:-$XC/bench/manifest} # another list (a subset of the lines) as the first argument
[ -f "$manifest" ] || { echo "cross_bench.sh: no $manifest (make cross-bench)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Instructions one image executes: the trace goes through a FIFO into the counter, never to disk.
count() { # target image
  mkfifo "$tmp/fifo"
  grep -c '^Trace' < "$tmp/fifo" > "$tmp/n" &
  reader=$!
  if ! DP_QEMU_TIMEOUT=600 sh scripts/cross_qemu.sh "$1" "$2" "$tmp/fifo" 2> "$tmp/err"; then
    wait $reader || true
    rm -f "$tmp/fifo"
    echo "cross_bench.sh: $2 failed: $(cat "$tmp/err")" >&2
    return 1
  fi
  wait $reader || true
  rm -f "$tmp/fifo"
  grep -q DPDONE "$tmp/err" || { echo "cross_bench.sh: $2 did not finish" >&2; return 1; }
  cat "$tmp/n"
}

# The core's .text (code and constants) at -Os on Cortex-M4: the `text` column of make cross's m4 Os row, every
# object (the save formats included); then what a firmware that does not save or load state links of the core
# with the contextual layer (the golden image: init and step of the cerebellum, reactive and contextual layers;
# --gc-sections keeps no save code), the figure issue #22's target is about.
if [ -f "$XC/m4-Os/core.list" ]; then
  set -- $(arm-none-eabi-size -t $(cat "$XC/m4-Os/core.list") | tail -n 1)
  echo "BENCH m4_Os_core_text_bytes $1 B (every core object, save formats included)"
fi
if [ -f "$XC/m4-Os/golden.map" ]; then
  # The controller (cerebellum, reactive and contextual layers) apart from the skin's decoder, which the golden
  # image links for its own stream: a firmware without a skin does not (its figure is the next line).
  echo "BENCH m4_Os_core_linked_no_save_bytes $(awk -v skip=/obj/src/skin/ -f scripts/cross_linked.awk "$XC/m4-Os/golden.map") B (target <= 4096; the controller with the contextual layer, without the skin's decoder)"
  echo "BENCH m4_Os_skin_decoder_linked_bytes $(awk -v only=/obj/src/skin/ -f scripts/cross_linked.awk "$XC/m4-Os/golden.map") B (the skin's decoder, in a firmware that has a skin)"
fi

while read -r target opt mode k1 k2; do
  n1=$(count "$target" "$XC/$target-$opt/bench-$mode-$k1.elf")
  n2=$(count "$target" "$XC/$target-$opt/bench-$mode-$k2.elf")
  name=$target; [ "$opt" = O2 ] || name=${target}_$opt
  per=$(awk -v a="$n1" -v b="$n2" -v k1="$k1" -v k2="$k2" 'BEGIN { printf "%.1f", (b - a) / (k2 - k1) }')
  basis=$(awk -v p="$per" 'BEGIN { printf "%.1f", p / 50 }')
  case $mode in
    ctrl)
      echo "BENCH ${name}_ctrl_step_instructions $per instr/step"
      case $name in
        m4) goal=" (target <= 32)" ;;
        m0plus) goal=" (target <= 110)" ;;
        *) goal="" ;;
      esac
      echo "BENCH ${name}_instructions_per_basis $basis instr/basis$goal"
      echo "$name $per" >> "$tmp/ctrl" ;;
    cereb)
      echo "BENCH ${name}_cereb_step_instructions $per instr/step"
      echo "BENCH ${name}_cereb_instructions_per_basis $basis instr/basis"
      echo "$target $per" >> "$tmp/fixed" ;;
    context)
      echo "BENCH ${name}_ctrl_with_context_step_instructions $per instr/step"
      echo "$name $per" >> "$tmp/context" ;;
    skin)
      echo "BENCH ${name}_skin_decode_step_instructions $per instr/step" ;;
    vision)
      echo "BENCH ${name}_vision_frame_instructions $per instr/frame" ;;
    f32)
      echo "BENCH ${name}_f32_cereb_step_instructions $per instr/step"
      echo "BENCH ${name}_f32_instructions_per_basis $basis instr/basis"
      echo "$target $per" >> "$tmp/float" ;;
  esac
done <<EOF_MANIFEST
$(cat "$manifest"; [ -n "${1:-}" ] || [ ! -f "$XC/bench/manifest-vision" ] || cat "$XC/bench/manifest-vision")
EOF_MANIFEST

# The contextual layer's own cost: the controller step with it minus the one without, same target and level.
if [ -f "$tmp/context" ]; then
  while read -r name c; do
    b=$(awk -v n="$name" '$1 == n { v = $2 } END { print v }' "$tmp/ctrl")
    [ -z "$b" ] || echo "BENCH ${name}_context_step_instructions $(awk -v c="$c" -v b="$b" 'BEGIN { printf "%.1f", c - b }') instr/step"
  done < "$tmp/context"
fi

# Fixed point against float32, the cerebellum step alone, both at -O2.
if [ -f "$tmp/float" ]; then
  while read -r target f; do
    x=$(awk -v t="$target" '$1 == t { v = $2 } END { print v }' "$tmp/fixed")
    [ -z "$x" ] || echo "BENCH ${target}_f32_over_fixed $(awk -v f="$f" -v x="$x" 'BEGIN { printf "%.1f", f / x }') x"
  done < "$tmp/float"
fi
