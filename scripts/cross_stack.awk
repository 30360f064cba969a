# Worst stack depth of one call of ROOT, from GCC's call graphs (-fcallgraph-info=su: .ci files, each function's
# own frame and its calls) and, for the library routines they call (libgcc's 64-bit helpers, memset...), the
# frames read from the linked image's disassembly (DIS, objdump -d). Input: the .ci files, then the disassembly.
# Prints "<bytes> <path>", or "FAIL <reason>" for recursion, a dynamic frame or a callee of unknown frame.
# Calls to SKIP (the assert hook, which ends the program) are left out.
function add_edge(a, b) {
    if (b == SKIP) return
    if (!((a SUBSEP b) in seen_edge)) { seen_edge[a, b] = 1; nout[a]++; out[a, nout[a]] = b }
}
function depth(f,    i, d, best, bestp) {
    if (f in memo) return memo[f]
    if (f in onstack) { fail = "recursion through " f; return 0 }
    if (!(f in frame)) { fail = "no frame known for " f; return 0 }
    onstack[f] = 1
    best = 0; bestp = ""
    for (i = 1; i <= nout[f]; i++) {
        d = depth(out[f, i])
        if (d > best) { best = d; bestp = path[out[f, i]] }
    }
    delete onstack[f]
    memo[f] = frame[f] + best
    path[f] = f "(" frame[f] ")" (bestp != "" ? " > " bestp : "")
    return memo[f]
}
# .ci: node lines with a frame, edge lines.
/^node: / && /bytes \(/ {
    match($0, /title: "[^"]*"/); name = substr($0, RSTART + 8, RLENGTH - 9)
    match($0, /[0-9]+ bytes \([a-z,]+\)/); s = substr($0, RSTART, RLENGTH)
    split(s, parts, " ")
    if (s ~ /dynamic/ && s !~ /bounded/) dynamic[name] = 1
    if (!(name in frame) || parts[1] + 0 > frame[name]) frame[name] = parts[1] + 0
    next
}
/^edge: / {
    match($0, /sourcename: "[^"]*"/); a = substr($0, RSTART + 13, RLENGTH - 14)
    match($0, /targetname: "[^"]*"/); b = substr($0, RSTART + 13, RLENGTH - 14)
    add_edge(a, b)
    next
}
# Disassembly: "<addr> <name>:" starts a function; pushes and sp adjustments give its frame, bl/jal its calls.
/^[0-9a-f]+ <[^>]+>:$/ {
    cur = $2; sub(/^</, "", cur); sub(/>:$/, "", cur)
    if (!(cur in frame)) { lib[cur] = 1; libframe[cur] = 0 }
    next
}
cur != "" && (cur in lib) {
    line = $0
    if (match(line, /\t(push|push\.w|stmdb(\.w)?[ \t]+sp!,)[ \t]*\{[^}]*\}/)) {
        regs = substr(line, RSTART, RLENGTH); sub(/^[^{]*\{/, "", regs); sub(/\}$/, "", regs)
        n = split(regs, r, ","); for (i = 1; i <= n; i++) libframe[cur] += (r[i] ~ /-/) ? 0 : 4
    }
    if (match(line, /\tvpush[ \t]*\{[^}]*\}/)) {
        regs = substr(line, RSTART, RLENGTH); sub(/^[^{]*\{/, "", regs); sub(/\}$/, "", regs)
        n = split(regs, r, ","); for (i = 1; i <= n; i++) libframe[cur] += (r[i] ~ /^ *d/) ? 8 : 4
    }
    if (match(line, /\tsub(\.w|w)?[ \t]+sp,[ \t]*(sp,[ \t]*)?#[0-9]+/)) {
        s = substr(line, RSTART, RLENGTH); sub(/.*#/, "", s); libframe[cur] += s + 0
    }
    if (match(line, /\tc?\.?add(i|i16sp)?[ \t]+sp,[ \t]*sp,[ \t]*-[0-9]+/)) {
        s = substr(line, RSTART, RLENGTH); sub(/.*-/, "", s); libframe[cur] += s + 0
    }
    if (match(line, /\t(bl|blx|b|b\.w|b\.n|jal|j|call|tail)[ \t]+([0-9a-f]+ )?<[^>+]+>/)) {
        s = substr(line, RSTART, RLENGTH); sub(/.*</, "", s); sub(/>$/, "", s)
        if (s != cur) libcall[cur, s] = 1
    }
    next
}
END {
    for (f in lib) frame[f] = libframe[f]
    for (k in libcall) { split(k, ab, SUBSEP); add_edge(ab[1], ab[2]) }
    for (f in dynamic) if (f != "") { print "FAIL dynamic stack frame in " f; exit 1 }
    d = depth(ROOT)
    if (fail != "") { print "FAIL " fail; exit 1 }
    print d, path[ROOT]
}
