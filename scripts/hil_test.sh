#!/bin/sh
# The HIL tests (make test-hil): a short run on each QEMU board, byte for byte against the host's run, then each
# fault of docs/embedded.md injected by firmware/tools/hil_proxy between paint_sim and the M0 board. Every
# emulator and proxy is started here, on Unix sockets in a private folder, stopped by its pid, bounded in time.
set -u
BUILD=${BUILD:-build}
XC=${XC:-build/cross}
SIM=$BUILD/bin/paint_sim
PROXY=$XC/tools/hil_proxy
ITER=${DP_HIL_ITERATIONS:-300}
FITER=150 # the faults hit frame 100 (iteration 91): 150 iterations see the run go on after it
ARGS="--config configs/default.yaml --runs 1 --condition adaptive --iterations $ITER --no-render"
FARGS="--config configs/default.yaml --runs 1 --condition adaptive --iterations $FITER --no-render"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/dacpaint-hil-test.XXXXXX") || exit 1
pids=""
cleanup() {
  for p in $pids; do kill "$p" 2>/dev/null; done
  for p in $pids; do wait "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 1' INT TERM
fails=0 checks=0
pass() { echo "  ok    $1"; checks=$((checks + 1)); }
bad() { echo "  FAIL  $1"; fails=$((fails + 1)); checks=$((checks + 1)); }

# Every file of the host run REF, the same in DIR: same_files DIR [REF].
same_files() {
  ref=${2:-$tmp/host}
  for f in "$ref"/*; do
    cmp -s "$f" "$1/$(basename "$f")" || { echo "    $(basename "$f") differs from the host run's"; return 1; }
  done
  [ "$(ls "$ref" | wc -l)" -eq "$(ls "$1" | wc -l)" ] || { echo "    not the host run's set of files"; return 1; }
}

echo "== HIL: 1 adaptive run, default config, $ITER iterations on each board, $FITER under each fault"
$SIM $ARGS --quiet --out "$tmp/host" && $SIM $FARGS --quiet --out "$tmp/host_f" ||
  { echo "hil_test: the host run failed"; exit 1; }

for t in m4 m0 rv32; do
  start=$(date +%s)
  if timeout -k 5 90 $SIM --hil qemu:$t $ARGS --out "$tmp/$t" 2> "$tmp/$t.err" && same_files "$tmp/$t"; then
    pass "qemu:$t: every file byte-identical to the host controller's ($(( $(date +%s) - start )) s)"
  else
    sed 's/^/    /' "$tmp/$t.err"; bad "qemu:$t"
  fi
done
[ -z "$(pgrep -f "$tmp" 2>/dev/null)" ] || bad "an emulator outlived its paint_sim"

# Issue #23's pushing teacher and corrective primitive over the link (version 3): the skin's decoded push, the
# border's side and inside in each sensor frame, the correction's direction in each command, the response and the
# correction's length in CONFIG. Both conditions on each board (one image of each class), against the host's run.
printf 'teacher:\n  push: true\nreactive:\n  response: correct\n' > "$tmp/push.yaml"
PARGS="--config $tmp/push.yaml --runs 1 --condition both --iterations 600 --no-render"
$SIM $PARGS --quiet --out "$tmp/host_push" || { echo "hil_test: the host run failed"; exit 1; }
corr=$(awk -F, 'NR > 1 && $14 == "home" { t[$16 " " $17] = 1 } END { n = 0; for (k in t) n++; print n }' \
  "$tmp/host_push/trace_adaptive_0.csv")
for t in m0 rv32; do
  start=$(date +%s)
  if [ "$corr" -gt 3 ] && timeout -k 5 90 $SIM --hil qemu:$t $PARGS --out "$tmp/push_$t" 2> "$tmp/push_$t.err" &&
     same_files "$tmp/push_$t" "$tmp/host_push"; then
    pass "qemu:$t, teacher.push and reactive.response correct: both conditions byte-identical ($corr response targets) ($(( $(date +%s) - start )) s)"
  else
    sed 's/^/    /' "$tmp/push_$t.err" 2>/dev/null; bad "qemu:$t with the push and the correction ($corr response targets)"
  fi
done
# What the images do not hold is refused before any run, with the reason (exit 2, no file).
printf 'cerebellum:\n  directional: true\nteacher:\n  push: true\nreactive:\n  response: correct\n' > "$tmp/dz.yaml"
$SIM --hil qemu:m0 --config "$tmp/dz.yaml" --runs 1 --iterations 50 --no-render --out "$tmp/dz" 2> "$tmp/dz.err"
rc=$?
if [ $rc -eq 2 ] && grep -q "direction-tuned microzones" "$tmp/dz.err" && [ ! -e "$tmp/dz/summary.csv" ]; then
  pass "cerebellum.directional refused with --hil (exit 2, the reason, no file)"
else
  sed 's/^/    /' "$tmp/dz.err"; bad "cerebellum.directional with --hil: exit $rc"
fi

# A serial port: the M0 image's UART on a pseudo-terminal (QEMU's pty backend), opened by paint_sim with termios as
# a real board's /dev/ttyACM0 would be. QEMU's pty is slow (tens of ms a frame): a short run.
PITER=40
$SIM --config configs/default.yaml --runs 1 --condition adaptive --iterations $PITER --no-render --quiet \
  --out "$tmp/host_p" || { echo "hil_test: the host run failed"; exit 1; }
qemu-system-arm -M microbit -device loader,file="$XC/m0plus-O2/hil.elf" -nographic -monitor none -nic none \
  -serial pty > "$tmp/pty.log" 2>&1 &
qpid=$!
pids="$pids $qpid"
n=0; while ! grep -qs 'redirected to /dev/pts/' "$tmp/pty.log" && [ $n -lt 500 ]; do sleep 0.02; n=$((n + 1)); done
pts=$(sed -n 's|.*redirected to \(/dev/pts/[0-9]*\).*|\1|p' "$tmp/pty.log")
start=$(date +%s)
if [ -n "$pts" ] && timeout -k 5 60 $SIM --hil "$pts" --baud 115200 --config configs/default.yaml --runs 1 \
     --condition adaptive --iterations $PITER --no-render --out "$tmp/pty" 2> "$tmp/pty.err" &&
   same_files "$tmp/pty" "$tmp/host_p"; then
  pass "serial port $pts (termios, 115200): $PITER iterations byte-identical ($(( $(date +%s) - start )) s)"
else
  sed 's/^/    /' "$tmp/pty.log" "$tmp/pty.err" 2>/dev/null; bad "serial port (pty)"
fi
kill "$qpid" 2>/dev/null; wait "$qpid" 2>/dev/null

# One fault: the M0 image under QEMU, the proxy in front of its UART, paint_sim talking to the proxy.
# fault NAME FAULT EXPECT PATTERN...: EXPECT is "same" (recovered, files identical) or "error" (a clear stop, no
# file); each PATTERN must appear in what paint_sim and the proxy printed.
fault() {
  name=$1 spec=$2 expect=$3
  shift 3
  d=$tmp/f_$name
  mkdir -p "$d"
  qemu-system-arm -M microbit -device loader,file="$XC/m0plus-O2/hil.elf" -nographic -monitor none -nic none \
    -serial unix:"$d/board.sock",server=on,wait=on > "$d/qemu.log" 2>&1 &
  qpid=$!
  pids="$pids $qpid"
  n=0; while [ ! -S "$d/board.sock" ] && [ $n -lt 500 ]; do sleep 0.02; n=$((n + 1)); done
  $PROXY "$d/proxy.sock" "$d/board.sock" "$spec" 60 2> "$d/proxy.log" &
  ppid=$!
  pids="$pids $ppid"
  n=0; while [ ! -S "$d/proxy.sock" ] && [ $n -lt 500 ]; do sleep 0.02; n=$((n + 1)); done
  start=$(date +%s)
  timeout -k 5 60 $SIM --hil "$d/proxy.sock" $FARGS --out "$d/out" 2> "$d/sim.err"
  rc=$?
  took=$(( $(date +%s) - start ))
  kill "$qpid" "$ppid" 2>/dev/null; wait "$qpid" 2>/dev/null; wait "$ppid" 2>/dev/null
  ok=1
  if [ "$expect" = same ]; then
    [ $rc -eq 0 ] || { echo "    paint_sim exited $rc"; ok=0; }
    [ $ok -eq 1 ] && { same_files "$d/out" "$tmp/host_f" || ok=0; }
  else
    [ $rc -eq 1 ] || { echo "    paint_sim exited $rc, not 1"; ok=0; }
    [ -z "$(ls "$d/out" 2>/dev/null)" ] || { echo "    files left: $(ls "$d/out")"; ok=0; }
  fi
  cat "$d/sim.err" "$d/proxy.log" > "$d/all.log"
  seen=""
  for pattern in "$@"; do
    m=$(grep -o -- "$pattern[^,;)]*" "$d/all.log" | head -1)
    if [ -n "$m" ]; then seen="$seen${seen:+; }${m# }"; else echo "    no '$pattern' in what paint_sim and the proxy said"; ok=0; fi
  done
  if [ $ok -eq 1 ]; then
    pass "$name ($spec): $expect; $seen [$took s]"
  else
    sed 's/^/    /' "$d/all.log"; bad "$name ($spec)"
  fi
}

# Host-to-board frames: 1 HELLO, 2 CONFIG, 3-9 the learned state (LOAD), then one SENSOR per iteration.
fault drop drop:100 same " [1-9][0-9]* retries"
fault corrupt corrupt:100 same " [1-9][0-9]* retries"
fault drop-reply drop-reply:100 same " [1-9][0-9]* retries"
fault corrupt-reply corrupt-reply:100 same " [1-9][0-9]* bad frames"
fault delay delay-reply:100:600 same " [1-9][0-9]* stale"
fault watchdog stall:100:1800 same "answered HOLD" "watchdog stopped its movements" " [1-9][0-9]* holds"
fault blackhole blackhole:100 error "the board is silent (no reply for"
fault cut cut:100 error "the link closed at iteration"

[ -z "$(pgrep -f "$tmp" 2>/dev/null)" ] || bad "an emulator or proxy outlived its test"
# The CUnit-style row make test's closing line counts (scripts/test_suite.sh).
echo "               tests  $checks  $checks  $((checks - fails))  $fails  0"
if [ $fails -ne 0 ]; then
  echo "hil_test: $fails failed"
  exit 1
fi
echo "hil_test: all passed"
