# Inside the HIL VM: the operator stops a LIVE visit with Ctrl-C. marvel --console --fresh runs
# on a copy of board hil-bench-can (its storage made writable, its console moved from stdio to
# ISO-TP on vcan0, the bus of its drives) while marvel-hil-bench mission plays the world, as in
# mission-can. marvel-console, the operator's tool, talks to it in interactive mode from a fifo
# the script writes: `run`, then `progress` (Ctrl-T) until the robot reports a move of view 4 or
# later that has just begun, then `abort` (Ctrl-C) at once. marvel-hil-mks-watch reads the
# turntable drive's frames on vcan0 beside them.
# Checks: the tlm progress lines (idle, then the visit's phase and view); run's err line (visit
# live-1 stopped at the view being moved to, nothing kept, 0 of 1 visits ran); nothing in the
# storage directory; status answers ok with "visits: 0 run" and "1 aborts"; the drive got one
# emergency stop, during that move, and the table stood short of the commanded view after it,
# the next command being the next visit's homing; the next run makes visit live-2 (ok 1 visit:
# new 1) and the save writes models.mdb; quit ends the session (ok bye), marvel-console exits 0
# and the bench's own checks pass (marvel exit 0, cameras, odometry, the table on the last view).
# HIL_FW_TIMEOUT: seconds before the bench kills the firmware (marvel itself is stopped 5 s
# earlier).
# shellcheck disable=SC2012 # the storage directory's names are the storage driver's
board=/run/abort-board
models=/run/abort-models
fifo=/run/abort-console.in
out=/run/abort-console.out    # what marvel-console printed: everything the robot sent
cerr=/run/abort-console.err   # marvel-console's own messages
bench_out=/run/abort-bench.out
watch_out=/run/abort-mks.out
fw_timeout="${HIL_FW_TIMEOUT:-210}"

say() { echo "mission-abort: $*"; }
failures=""
fail() {
  failures="$failures
  $*"
  say "FAIL: $*"
}
dump() {
  say "marvel-console output:"
  sed 's/^/  | /' "$out" 2>/dev/null
  say "marvel-console stderr:"
  sed 's/^/  | /' "$cerr" 2>/dev/null
  say "the bench (fw| is marvel's own output):"
  sed 's/^/  | /' "$bench_out" 2>/dev/null
  say "the MKS drive's frames (marvel-hil-mks-watch):"
  sed 's/^/  | /' "$watch_out" 2>/dev/null
}
fatal() {
  fail "$*"
  dump
  say "FAIL:$failures"
  exit 1
}
now() { cut -d' ' -f1 /proc/uptime; }
lines() { wc -l <"$out"; }

# wait_for REGEX FILE SECONDS [LINE]: true as soon as a line of FILE after line LINE matches the
# extended REGEX; false after SECONDS.
wait_for() {
  wf_end=$(($(date +%s) + $3))
  while ! tail -n +"$((${4:-0} + 1))" "$2" 2>/dev/null | grep -Eq -- "$1"; do
    [ "$(date +%s)" -ge "$wf_end" ] && return 1
    sleep 0.1
  done
  return 0
}
# send LINE: one typed line to marvel-console (the words abort and progress are the robot's
# real-time bytes, sent at once).
send() { echo "$1" >&3; }
# ask COMMAND SECONDS: sends COMMAND and waits for its status line; $reply holds the reply's
# lines (data lines and the status line, telemetry left out). False without an answer in time.
ask() {
  ask_mark=$(lines)
  send "$1"
  reply=""
  wait_for '^(ok|err )' "$out" "$2" "$ask_mark" || return 1
  reply=$(tail -n +"$((ask_mark + 1))" "$out" | awk '/^tlm / { next } { print } /^(ok|err )/ { exit }')
  return 0
}
# progress SECONDS: sends Ctrl-T and waits for the robot's tlm progress line, in $tlm.
progress() {
  pr_mark=$(lines)
  send progress
  tlm=""
  wait_for '^tlm progress ' "$out" "$1" "$pr_mark" || return 1
  tlm=$(tail -n +"$((pr_mark + 1))" "$out" | grep '^tlm progress ' | head -1)
  return 0
}
field() { echo "$2" | sed -n "s/.* $1=\\([^ ]*\\).*/\\1/p"; }
has() { printf '%s\n' "$2" | grep -Eq -- "$1"; }

if ! marvel --help 2>&1 | grep -q -- --console; then
  say "SKIP: this marvel has no --console"
  exit 77
fi

# The CAN bench board with its storage moved to a writable, absolute directory and its console
# moved from stdio to ISO-TP on the drives' bus (marvel-console's default ids: it sends on 0x7E0,
# the robot on 0x7E8; clear of the drive's id and the ODrive nodes' CANSimple ids).
rm -rf "$board" "$models" "$fifo" "$out" "$cerr" "$bench_out" "$watch_out"
mkdir -p "$board"
cp /hil/boards/hil-bench-can/board.toml "$board/board.toml"
sed -i -e "s|^directory = \"\\.\\./\\.\\./var/hil-bench-can\"\$|directory = \"$models\"|" \
  -e 's|^kind = "stdio"$|kind = "can"\nbus = "vcan0"\ntx_id = 0x7E8\nrx_id = 0x7E0|' \
  "$board/board.toml"
if ! grep -q "^directory = \"$models\"\$" "$board/board.toml" ||
  ! grep -q '^bus = "vcan0"$' "$board/board.toml" || ! grep -q '^tx_id = 0x7E8$' "$board/board.toml"; then
  say "FAIL: the board edit did not apply:"
  cat "$board/board.toml"
  exit 1
fi
# The drive as the board configures it, for reading its frames.
node=$(sed -n 's/^node_id = \([0-9]*\).*/\1/p' "$board/board.toml")
gear=$(sed -n 's/^gear_ratio = \([0-9.]*\).*/\1/p' "$board/board.toml")
ppr=$(sed -n 's/^pulses_per_rev = \([0-9]*\).*/\1/p' "$board/board.toml")
accuracy=$(sed -n 's/^angle_accuracy_deg = \([0-9.]*\).*/\1/p' "$board/board.toml")
step=$(sed -n 's/^step_angle_deg = \([0-9.]*\).*/\1/p' "$board/board.toml")

start=$(date +%s)
marvel-hil-mks-watch --interface vcan0 --node "$node" --gear "$gear" --pulses-per-rev "$ppr" \
  >"$watch_out" 2>&1 &
watch=$!
wait_for '^mks-watch: listening ' "$watch_out" 10 || fatal "marvel-hil-mks-watch did not start"

# marvel-console listens before the robot starts (the banner is sent once, at the start). Its
# input is the fifo, held open on descriptor 3 until the end.
mkfifo "$fifo" || fatal "mkfifo $fifo"
marvel-console --can vcan0 --tx-id 0x7E0 --rx-id 0x7E8 --timeout 60 <"$fifo" >"$out" 2>"$cerr" &
console=$!
exec 3>"$fifo"

# The world and the firmware, as in mission-can (the bench kills only its child at its
# timeout, so timeout stops marvel first).
marvel-hil-bench mission --board "$board" --sequence /hil/sequence --timeout "$fw_timeout" \
  --expect-status 0 \
  -- timeout $((fw_timeout - 5)) marvel --board "$board" --console --fresh >"$bench_out" 2>&1 &
bench=$!

wait_for 'help lists the commands' "$out" 90 || fatal "no banner from the robot's CAN console within 90 s"
say "banner after $(($(date +%s) - start)) s"
wait_for "^device turntable: " "$out" 5 || true
grep -q '^visits: from the board.s devices' "$out" ||
  fail "the banner does not say the visits come from the board's devices"
grep -q '^device camera: v4l2 left /dev/video' "$out" || fail "the banner names no opened V4L2 camera"

# Idle: Ctrl-T answers with the idle state.
if progress 10; then
  has '^tlm progress state=idle visits=0 places=0 ' "$tlm" ||
    fail "Ctrl-T while idle: '$tlm' (expected 'tlm progress state=idle visits=0 places=0 ...')"
else
  fail "Ctrl-T while idle: no tlm progress line within 10 s"
fi

# The live visit: Ctrl-T every 0.2 s until a move of view 4 or later has just begun (a view
# number above the previous answer's: the robot answers at its next progress check, so a Ctrl-T
# sent while it processes a view is answered when the next move starts), then Ctrl-C at once.
run_mark=$(lines)
send run
run_sent=$(now)
deadline=$(($(date +%s) + 120))
prev_view=0
visit_tlm=""
caught=""
samples=0
while [ "$(date +%s)" -lt "$deadline" ]; do
  if tail -n +"$((run_mark + 1))" "$out" | grep -Eq '^(ok|err )'; then
    break  # the run answered before a move was caught
  fi
  if progress 5; then
    samples=$((samples + 1))
    phase=$(field phase "$tlm")
    view=$(field view "$tlm" | cut -d/ -f1)
    if has '^tlm progress state=visit label=live-1 run=1/1 phase=[a-z_]+ view=[0-9]+/8 ' "$tlm"; then
      [ -n "$visit_tlm" ] || visit_tlm="$tlm"
      if [ "$phase" = move ] && [ "$view" -ge 4 ] && [ "$view" -gt "$prev_view" ]; then
        send abort
        abort_sent=$(now)
        caught="$tlm"
        break
      fi
      prev_view=$view
    fi
  fi
  sleep 0.2
done
[ -n "$visit_tlm" ] ||
  fail "Ctrl-T during the visit: no 'tlm progress state=visit label=live-1 run=1/1 phase=... view=.../8' line ($samples answers)"
[ -n "$caught" ] || fatal "no move of view 4 or later caught by Ctrl-T ($samples answers, the last: '$tlm')"
say "Ctrl-T answered $samples times; caught: $caught"
say "abort sent $(awk -v a="$abort_sent" -v b="$run_sent" 'BEGIN { printf "%.1f", a - b }') s after run"

# run's answer: the err line of the abort.
wait_for '^(ok|err )' "$out" 30 "$run_mark" || fatal "run: no answer within 30 s of the abort"
answered=$(now)
run_reply=$(tail -n +"$((run_mark + 1))" "$out" | grep -E '^(ok|err )' | head -1)
say "run: $run_reply ($(awk -v a="$answered" -v b="$abort_sent" 'BEGIN { printf "%.2f", a - b }') s after the abort)"
awk -v a="$answered" -v b="$abort_sent" 'BEGIN { exit !(a - b < 10) }' ||
  fail "run answered the abort only after $(awk -v a="$answered" -v b="$abort_sent" 'BEGIN { print a - b }') s"
# The abort lands in the move Ctrl-T reported unless this machine is slow enough for it to
# arrive after that move (more than a second late): then it stops the visit at a later step of
# the same or a later view (its capture, its processing or the next move), which is no fault.
err_re='^err run: aborted by the operator: visit live-1 stopped at view [0-9]+ \([0-9.]+ deg\): (move|capture|view processing); nothing of it was kept \(0 of 1 visits ran\)$'
abort_view=""
abort_deg=""
abort_stage=""
if has "$err_re" "$run_reply"; then
  abort_view=$(echo "$run_reply" | sed -n 's/.* stopped at view \([0-9]*\) (\([0-9.]*\) deg).*/\1/p')
  abort_deg=$(echo "$run_reply" | sed -n 's/.* stopped at view \([0-9]*\) (\([0-9.]*\) deg).*/\2/p')
  abort_stage=$(echo "$run_reply" | sed -n 's/.* deg): \([a-z ]*\); nothing.*/\1/p')
  caught_view=$(field view "$caught" | cut -d/ -f1)
  [ "$abort_view" -ge $((caught_view - 1)) ] ||
    fail "the visit stopped at view $abort_view, before the move Ctrl-T reported (view $caught_view/8 = index $((caught_view - 1)))"
  [ "$abort_view" -eq $((caught_view - 1)) ] && [ "$abort_stage" = move ] ||
    say "NOTE: the abort arrived after the move Ctrl-T reported: it stopped view $abort_view's $abort_stage"
else
  fail "run: '$run_reply' (expected 'err run: aborted by the operator: visit live-1 stopped at view N (A deg): move; nothing of it was kept (0 of 1 visits ran)')"
fi

# Nothing of the aborted visit was stored.
if [ -n "$(ls -A "$models" 2>/dev/null)" ]; then
  fail "the aborted visit left files in $models: $(ls -A "$models" | tr '\n' ' ')"
else
  say "nothing in $models after the aborted visit"
fi

# The console goes on: status counts the abort and no visit.
if ask status 30; then
  has '^ok' "$(echo "$reply" | tail -1)" || fail "status after the abort: $(echo "$reply" | tail -1)"
  has '^  visits: 0 run' "$reply" || fail "status after the abort does not say 'visits: 0 run'"
  has '^  console: .*, 1 aborts$' "$reply" || fail "status after the abort does not count '1 aborts'"
  say "status after the abort:"
  echo "$reply" | sed 's/^/  | /'
else
  fail "status after the abort: no answer within 30 s"
fi
if progress 10; then
  has '^tlm progress state=idle visits=0 places=0 ' "$tlm" ||
    fail "Ctrl-T after the abort: '$tlm' (expected state=idle visits=0 places=0)"
else
  fail "Ctrl-T after the abort: no tlm progress line within 10 s"
fi

# The next visit runs whole: the table and the cameras recovered, and the save writes.
if ask run 150; then
  status_line=$(echo "$reply" | tail -1)
  has '^ok 1 visit: new 1$' "$status_line" || fail "the second run: '$status_line' (expected 'ok 1 visit: new 1')"
  has 'visit live-2 ' "$reply" || fail "the second run: no line of visit live-2"
  say "the second run:"
  echo "$reply" | sed 's/^/  | /'
else
  fail "the second run: no answer within 150 s"
fi
if [ -f "$models/models.mdb" ]; then
  say "saved in $models: $(ls "$models" | tr '\n' ' ')"
else
  fail "no models.mdb in $models after the completed visit ($(ls -A "$models" 2>/dev/null | tr '\n' ' '))"
fi
if ask places 30; then
  has '^ok 1 places$' "$(echo "$reply" | tail -1)" || fail "places: $(echo "$reply" | tail -1)"
else
  fail "places: no answer within 30 s"
fi
if ask status 30; then
  has '^  visits: 1 run' "$reply" || fail "status at the end does not say 'visits: 1 run'"
  has '^  console: .*, 1 aborts$' "$reply" || fail "status at the end does not count '1 aborts'"
else
  fail "status at the end: no answer within 30 s"
fi
if ask quit 30; then
  has '^ok bye$' "$(echo "$reply" | tail -1)" || fail "quit: $(echo "$reply" | tail -1)"
else
  fail "quit: no answer within 30 s"
fi

# The end of marvel-console's input: it exits when no answer is awaited.
exec 3>&-
n=0
while kill -0 "$console" 2>/dev/null && [ "$n" -lt 70 ]; do
  sleep 1
  n=$((n + 1))
done
kill -0 "$console" 2>/dev/null && { fail "marvel-console still runs 70 s after its input ended"; kill "$console"; }
wait "$console"
console_status=$?
[ "$console_status" -eq 0 ] || fail "marvel-console exited $console_status"

# The bench ends with the firmware (marvel exits at quit), then checks the world's side.
n=0
while kill -0 "$bench" 2>/dev/null && [ "$n" -lt 60 ]; do
  sleep 1
  n=$((n + 1))
done
kill -0 "$bench" 2>/dev/null && { fail "the bench still runs 60 s after quit"; kill "$bench"; }
wait "$bench"
bench_status=$?
[ "$bench_status" -eq 0 ] || fail "the bench exited $bench_status (its FAIL lines are in its output below)"

# The drive's side: one emergency stop, during the aborted move, the table short of the view.
kill -TERM "$watch"
wait "$watch"
say "the MKS drive's frames:"
grep -v ' s reply: ' "$watch_out" | sed 's/^/  | /'
if [ -n "$abort_stage" ] && [ "$abort_stage" != move ]; then
  # Stopped between moves: the table stood on the view, and nothing had to stop it.
  grep -q '^mks-watch: summary: .* 0 emergency stops;' "$watch_out" ||
    fail "the visit stopped in its $abort_stage, yet the drive got an emergency stop: $(grep '^mks-watch: summary' "$watch_out")"
elif ! grep -q '^mks-watch: summary: .* 1 emergency stops;' "$watch_out"; then
  fail "the drive did not get exactly one emergency stop: $(grep '^mks-watch: summary' "$watch_out")"
fi
if [ -z "$abort_stage" ] || [ "$abort_stage" = move ]; then
  stop_line=$(grep '^mks-watch: stop 1 at ' "$watch_out")
  stop_re='^mks-watch: stop 1 at [0-9.]+ s during the move to [0-9.]+ deg \(from [0-9.]+ deg\): the table stood at [0-9.]+ deg after it, [0-9.]+ deg short of the target; next command: home at '
  if has "$stop_re" "$stop_line"; then
    target=$(echo "$stop_line" | sed -n 's/.* during the move to \([0-9.]*\) deg.*/\1/p')
    short=$(echo "$stop_line" | sed -n 's/.*, \([0-9.]*\) deg short of the target.*/\1/p')
    if [ -n "$abort_deg" ]; then
      awk -v a="$target" -v b="$abort_deg" 'BEGIN { d = a - b; exit !(d < 0.01 && d > -0.01) }' ||
        fail "the drive was stopped in the move to $target deg, the console says view $abort_view ($abort_deg deg)"
    fi
    awk -v s="$short" -v acc="$accuracy" -v st="$step" 'BEGIN { exit !(s > acc && s < st) }' ||
      fail "the table stood $short deg short of the target after the stop (expected more than the board's accuracy, $accuracy deg, and less than a step, $step deg)"
  else
    fail "the drive's stop: '$stop_line' (expected a stop during the move, the table's position after it, then the next visit's homing)"
  fi
fi

say "session of $(($(date +%s) - start)) s; marvel-console exit $console_status, bench exit $bench_status"
if [ -n "$failures" ]; then
  dump
  say "FAIL:$failures"
  exit 1
fi
say "marvel-console output:"
sed 's/^/  | /' "$out"
say "the bench's checks:"
grep '^hil-bench: ' "$bench_out" | sed 's/^/  | /'
say "PASS: Ctrl-T reported the move, Ctrl-C stopped it (the drive's emergency stop, the table short of view $abort_view), nothing was kept, the next visit ran and saved"
exit 0
