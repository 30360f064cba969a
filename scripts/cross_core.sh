#!/bin/sh
# Checks one cross build of the core and prints its row of the `make cross` table:
#   cross_core.sh TARGET DIR
# DIR holds the core's objects (listed in DIR/core.list, with their .ci call graphs), state_size.o and load.elf, the
# deployment firmware linked with them (its map gives what of the core a linked image keeps, its disassembly
# the frames of the library routines the core calls). Fails when cross_forbid.sh finds floating point, the
# heap, stdio or a division in the core.
set -eu
[ $# -eq 2 ] || { echo "usage: cross_core.sh m0plus|m3|m4|m7|rv32 DIR" >&2; exit 2; }
target=$1 dir=$2 elf=$2/load.elf
case $target in rv32) tp=riscv64-unknown-elf- ;; *) tp=arm-none-eabi- ;; esac
objs=$(cat "$dir/core.list")
status=0
bad() { echo "cross: $target ($dir): $*" >&2; status=1; }

sh scripts/cross_forbid.sh "$target" $objs || status=1

# Sizes of the core's objects (.text includes the read-only tables) and of what the linked image keeps of them,
# the state of the default config, one step's stack.
set -- $("${tp}size" -t $objs | tail -n 1)
text=$1 data=$2 bss=$3
linked=$(awk -f scripts/cross_linked.awk "$dir/load.map")
hex=$("${tp}nm" -S "$dir/obj/firmware/state_size.o" | awk '$4 == "dp_fw_size_state" { print $2 }')
[ -n "$hex" ] && state=$((0x$hex)) || { bad "no dp_fw_size_state in state_size.o"; state=?; }
stack=$( { cat $(printf '%s\n' $objs | sed 's/\.o$/.ci/'); "${tp}objdump" -d --no-show-raw-insn "$elf"; } |
         awk -v ROOT=dp_ctrl_step -v SKIP=dp_assert_failed -f scripts/cross_stack.awk) || true
case $stack in
  ""|FAIL*) bad "stack analysis: ${stack:-no result}"; depth=? ;;
  *) depth=${stack%% *} ;;
esac
printf '%-8s %-4s %6s %5s %5s %7s %9s %9s  %s\n' "$target" "${dir##*-}" "$text" "$data" "$bss" "$linked" "$state" "$depth" \
  "${stack#* }"

# The perception (issue #24): one dp_vision_step's worst stack and the RAM of its image (frame, work, state,
# everything in .data and .bss of vision.elf, which also holds the golden stream's few words).
velf=$dir/vision.elf
if [ -f "$velf" ]; then
  vstack=$( { cat $(printf '%s\n' $objs | sed 's/\.o$/.ci/'); "${tp}objdump" -d --no-show-raw-insn "$velf"; } |
            awk -v ROOT=dp_vision_step -v SKIP=dp_assert_failed -f scripts/cross_stack.awk) || true
  case $vstack in
    ""|FAIL*) bad "vision stack analysis: ${vstack:-no result}"; vdepth=? ;;
    *) vdepth=${vstack%% *} ;;
  esac
  set -- $("${tp}size" "$velf" | tail -n 1)
  printf '%-8s %-4s %s\n' "" "" "vision: dp_vision_step stack ${vdepth} B, image RAM (.data + .bss) $(( $2 + $3 )) B"
fi
exit $status
