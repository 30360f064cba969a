#!/bin/sh
# Checks one cross build of the core and prints its row of the `make cross` table:
#   cross_core.sh TARGET DIR TOOL_PREFIX IMAGE.elf
# DIR holds the core's objects (DIR/obj/src/*/*.o with their .ci call graphs) and state_size.o; IMAGE is a
# firmware linked with them, whose disassembly gives the frames of the library routines the core calls.
# Fails when a core object refers to floating point, the heap, stdio or a division (helper or instruction).
set -eu
[ $# -eq 4 ] || { echo "usage: cross_core.sh TARGET DIR TOOL_PREFIX IMAGE.elf" >&2; exit 2; }
target=$1 dir=$2 tp=$3 elf=$4
objs=$(ls "$dir"/obj/src/*/*.o)
status=0
bad() { echo "cross: $target ($dir): $*" >&2; status=1; }

# Undefined symbols: soft-float and libm routines, the heap, stdio, and every division helper of libgcc.
forbidden='^(__aeabi_[fd].*|__aeabi_c[fd].*|__.*[sdt]f[0-9]?|__.*(sf|df|tf)[0-9a-z]*|(sqrt|sin|cos|tan|exp|log|pow|floor|ceil|fabs|round|lround|fmod)f?|malloc|free|calloc|realloc|_?sbrk|_malloc_r|_free_r|_realloc_r|_calloc_r|aligned_alloc|posix_memalign|_?_?(v|f|s|sn|vf|vs|vsn|i|fi|si)?printf(_r)?|_?_?(v|f|s|vs|vf)?scanf|puts|_puts_r|putchar|fputs|fputc|putc|fwrite|fflush|stdout|stderr|_impure_ptr|__aeabi_u?idiv(mod)?|__aeabi_u?ldivmod|__(u?div|u?mod)[sdt]i3|__u?divmod[sdt]i4)$'
for o in $objs; do
  refs=$("${tp}nm" -u "$o" | awk '{print $NF}' | grep -E "$forbidden" || true)
  [ -z "$refs" ] || bad "$(basename "$o") refers to $(echo $refs)"
done

# Instructions: no FPU instruction even where the ABI allows them (M4, M7 hard-float), no hardware divide.
case $target in
  rv32) insn='	(div|divu|rem|remu|f[a-z.]+\.[sdq]|flw|fsw|fld|fsd|fmv\.[a-z.]+|fcvt\.[a-z.]+|frcsr|fscsr|frflags|fsflags)[ 	]' ;;
  *)    insn='	(v[a-z][a-z0-9.]*|sdiv|udiv)[ 	]' ;;
esac
for o in $objs; do
  hits=$("${tp}objdump" -d "$o" | grep -E "$insn" | head -3 || true)
  [ -z "$hits" ] || bad "$(basename "$o") contains FPU or divide instructions: $(echo "$hits" | tr -s ' \t' ' ')"
done

# Sizes of the core's objects (.text includes the read-only tables), the state of the default config, one step's stack.
set -- $("${tp}size" -t $objs | tail -n 1)
text=$1 data=$2 bss=$3
hex=$("${tp}nm" -S "$dir/obj/firmware/state_size.o" | awk '$4 == "dp_fw_size_state" { print $2 }')
[ -n "$hex" ] && state=$((0x$hex)) || { bad "no dp_fw_size_state in state_size.o"; state=?; }
stack=$( { cat $(ls "$dir"/obj/src/*/*.ci); "${tp}objdump" -d --no-show-raw-insn "$elf"; } |
         awk -v ROOT=dp_ctrl_step -v SKIP=dp_assert_failed -f scripts/cross_stack.awk) || true
case $stack in
  ""|FAIL*) bad "stack analysis: ${stack:-no result}"; depth=? ;;
  *) depth=${stack%% *} ;;
esac
printf '%-8s %-4s %6s %5s %5s %9s %9s  %s\n' "$target" "${dir##*-}" "$text" "$data" "$bss" "$state" "$depth" "${stack#* }"
exit $status
