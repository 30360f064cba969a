#!/bin/sh
# Fails (status 1, one line per finding on stderr) when an object of the core refers to floating point, the heap,
# stdio or a division, as a library routine or as an instruction: cross_forbid.sh TARGET OBJECT...
# The FPU instructions are looked for even where the ABI allows them (M4, M7 hard-float), and the divide
# instructions of M3/M4/M7 and RV32IM as well as the helpers M0 would call.
set -eu
[ $# -ge 2 ] || { echo "usage: cross_forbid.sh m0plus|m3|m4|m7|rv32 OBJECT..." >&2; exit 2; }
target=$1
shift
case $target in
  rv32) tp=riscv64-unknown-elf-
        fpu='	(f[a-z]+\.[sdqh]|flw|fsw|fld|fsd|fmv\.[a-z.]+|fcvt\.[a-z.]+|frcsr|fscsr|frflags|fsflags|frrm|fsrm)[ 	]'
        div='	(div|divu|rem|remu)[ 	]' ;;
  *)    tp=arm-none-eabi-
        fpu='	v[a-z][a-z0-9.]*[ 	]'
        div='	(sdiv|udiv)[ 	]' ;;
esac
float_syms='^(__aeabi_(f|d|cf|cd|i2f|ui2f|l2f|ul2f|i2d|ui2d|l2d|ul2d).*|__[a-z]*(sf|df|tf|xf|hf)[a-z]*[0-9]*|(sqrt|sin|cos|tan|exp|log|pow|floor|ceil|fabs|round|lround|fmod|ldexp|frexp)[fl]?)$'
heap_syms='^(malloc|free|calloc|realloc|_?sbrk|_sbrk_r|_malloc_r|_free_r|_realloc_r|_calloc_r|aligned_alloc|posix_memalign|memalign)$'
stdio_syms='^(_?_?(f|s|sn|v|vf|vs|vsn|i|fi|si|as|asn)?printf(_r)?|_?_?(f|s|v|vf|vs)?scanf(_r)?|puts|_puts_r|putchar|_putchar_r|fputs|fputc|putc|fwrite|fread|fflush|fopen|fclose|stdout|stderr|stdin|_impure_ptr)$'
div_syms='^(__aeabi_u?idiv(mod)?|__aeabi_u?ldivmod|__(u?div|u?mod)[sdt]i3|__u?divmod[sdt]i4)$'

status=0
for o in "$@"; do
  syms=$("${tp}nm" -u "$o" | awk '{ print $NF }')
  insns=$("${tp}objdump" -d --no-show-raw-insn "$o")
  name=$(basename "$o")
  for rule in "floating point:$float_syms" "heap:$heap_syms" "stdio:$stdio_syms" "division:$div_syms"; do
    hits=$(printf '%s\n' "$syms" | grep -E "${rule#*:}" | tr '\n' ' ' || true)
    [ -z "$hits" ] || { echo "cross: $target $name: ${rule%%:*} routine: $hits" >&2; status=1; }
  done
  hits=$(printf '%s\n' "$insns" | grep -E "$fpu" | head -n 3 | tr -s ' \t\n' ' ' || true)
  [ -z "$hits" ] || { echo "cross: $target $name: floating point (FPU) instructions: $hits" >&2; status=1; }
  hits=$(printf '%s\n' "$insns" | grep -E "$div" | head -n 3 | tr -s ' \t\n' ' ' || true)
  [ -z "$hits" ] || { echo "cross: $target $name: division instructions: $hits" >&2; status=1; }
done
exit $status
