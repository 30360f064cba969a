# Bytes of the core's code and constants that a linked image keeps (--gc-sections drops what it does not call):
# the sizes of every .text*/.rodata* input section from the core's objects (path containing /obj/src/) in an
# ld map file. Input: IMAGE.map. Prints one number. -v only=RE counts only the objects whose path matches RE,
# -v skip=RE leaves out those that match it (e.g. /obj/src/skin/: a sensor's decoder, not the controller).
/^Linker script and memory map/ { inmap = 1; next }
!inmap { next }
# An input section: " .name [addr size file]"; a long name puts addr, size and file on the next line.
/^ \.[^ ]+$/ { pending = $1; next }
{
    if (pending != "" && $1 ~ /^0x/) { name = pending; addr = $1; size = $2; file = $3 }
    else if ($1 ~ /^\./ && $2 ~ /^0x/ && NF >= 4) { name = $1; addr = $2; size = $3; file = $4 }
    else { pending = ""; next }
    pending = ""
    if (file ~ /\/obj\/src\// && name ~ /^\.(text|rodata)/ && (only == "" || file ~ only) && (skip == "" || file !~ skip))
        total += hex(size)
}
function hex(s,    v, i, c) {
    v = 0; s = tolower(substr(s, 3))
    for (i = 1; i <= length(s); i++) { c = index("0123456789abcdef", substr(s, i, 1)) - 1; v = v * 16 + c }
    return v
}
END { print total + 0 }
