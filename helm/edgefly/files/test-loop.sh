#!/bin/bash
# The `helm test` check of one vehicle (templates/tests/test-loop.yaml; bash, awk and coreutils of
# the edgefly image). Records the vehicle's topics for EDGEFLY_TEST_DURATION_S with
# edgefly-recorder (passive: it only listens, so it is safe with a real robot) and scrapes every
# MPC replica's /healthz and /metrics (and, with the simulation, the relay's) at the start of the
# window and after the recording. Then it judges the last EDGEFLY_TEST_WINDOW_S seconds:
#   - relay state EDGEFLY_TEST_STATE in every relay/status sample of the window;
#   - commands arriving at the relay (relay/loop_timing) and accepted by it: at least
#     EDGEFLY_TEST_MIN_COMMAND_HZ, largest gap between two of them <= EDGEFLY_TEST_MAX_GAP_MS;
#   - RMS tracking error (tracking.csv: |p - p_ref| per odometry sample) <= EDGEFLY_TEST_MAX_RMS_M;
#   - every MPC replica: /healthz 200 "solving" at both scrapes, solves rising at
#     >= EDGEFLY_TEST_MIN_SOLVE_HZ between them, no hover safe plan between them;
#   - the relay (simulation only): /healthz and edgefly_relay_state in the expected state at both
#     scrapes, accepted commands rising at >= EDGEFLY_TEST_MIN_COMMAND_HZ.
# Every check first requires its sample count (the window's length times the stated minimum rate;
# relay status at least EDGEFLY_TEST_MIN_STATUS_HZ): too few samples fail the check, never pass it.
#
#   test-loop.sh RECORDER-COMMAND...   record into EDGEFLY_TEST_OUT, scrape, judge (the pod)
#   test-loop.sh --judge RUN_DIR       judge a run folder that holds the recorder's CSVs and
#                                      scrapes/ (test/system/helm/test_loop_checks.sh)
# Env (set by the pod spec): EDGEFLY_TEST_VEHICLE, _DURATION_S, _WINDOW_S, _STATE, _MAX_RMS_M,
# _MAX_GAP_MS, _MIN_STATUS_HZ, _MIN_COMMAND_HZ, _MIN_TRACKING_HZ, _MIN_SOLVE_HZ, _OUT,
# EDGEFLY_TEST_MPC ("mpc-a=HOST:PORT mpc-b=HOST:PORT"), EDGEFLY_TEST_RELAY ("HOST:PORT" or empty).
set -u
: "${EDGEFLY_TEST_VEHICLE:?}" "${EDGEFLY_TEST_DURATION_S:?}" "${EDGEFLY_TEST_WINDOW_S:?}" "${EDGEFLY_TEST_STATE:?}"
: "${EDGEFLY_TEST_MAX_RMS_M:?}" "${EDGEFLY_TEST_MAX_GAP_MS:?}" "${EDGEFLY_TEST_MIN_STATUS_HZ:?}"
: "${EDGEFLY_TEST_MIN_COMMAND_HZ:?}" "${EDGEFLY_TEST_MIN_TRACKING_HZ:?}" "${EDGEFLY_TEST_MIN_SOLVE_HZ:?}"
mpcs=${EDGEFLY_TEST_MPC:-}
relay=${EDGEFLY_TEST_RELAY:-}
D=$EDGEFLY_TEST_DURATION_S W=$EDGEFLY_TEST_WINDOW_S want=$EDGEFLY_TEST_STATE
fails=0
ok() { echo "test-loop: ok   $*"; }
bad() { echo "test-loop: FAIL $*"; fails=$((fails + 1)); }

# GET http://HOST:PORT/PATH over bash's /dev/tcp (the image has no curl): the body to FILE, the
# HTTP status to stdout (000 when nothing answered within 5 s).
http_get() {
  local raw=$4.raw code
  # shellcheck disable=SC2016  # expanded by the inner bash
  timeout 5 bash -c 'exec 3<>"/dev/tcp/$1/$2" || exit 1
    printf "GET %s HTTP/1.0\r\nHost: %s\r\nConnection: close\r\n\r\n" "$3" "$1" >&3
    cat <&3' _ "$1" "$2" "$3" > "$raw" 2>/dev/null
  code=$(head -n 1 "$raw" | awk '{ print $2 }')
  awk 'body { print } /^\r?$/ { body = 1 }' "$raw" | tr -d '\r' > "$4"
  rm -f "$raw"
  echo "${code:-000}"
}

# Scrape N of every endpoint into DIR/scrapes: N-NAME.healthz ("CODE BODY"), N-NAME.metrics
# (body, with its HTTP status in N-NAME.metrics.code), and "N NAME EPOCH_S" lines in times.
scrape() {
  local n=$1 dir=$2/scrapes e name hp host port code
  mkdir -p "$dir"
  for e in $mpcs ${relay:+relay=$relay}; do
    name=${e%%=*} hp=${e#*=}
    host=${hp%:*} port=${hp##*:}
    echo "$n $name $(date +%s.%N)" >> "$dir/times"
    code=$(http_get "$host" "$port" /healthz "$dir/$n-$name.healthz.body")
    echo "$code $(tr -d '\n' < "$dir/$n-$name.healthz.body")" > "$dir/$n-$name.healthz"
    rm -f "$dir/$n-$name.healthz.body"
    http_get "$host" "$port" /metrics "$dir/$n-$name.metrics" > "$dir/$n-$name.metrics.code"
  done
}

# Sum of the samples of one metric (every label set) in a scrape; "none" if it has none.
metric() {
  awk -v m="$1" 'index($0, m "{") == 1 || index($0, m " ") == 1 { s += $NF; n++ }
    END { if (n) printf "%.17g\n", s; else print "none" }' "$2" 2>/dev/null || echo none
}

judge() {
  local dir=$1 s=$1/scrapes f
  local min_status min_cmd min_track
  min_status=$(awk -v w="$W" -v r="$EDGEFLY_TEST_MIN_STATUS_HZ" 'BEGIN { printf "%d", w * r + 0.999999 }')
  min_cmd=$(awk -v w="$W" -v r="$EDGEFLY_TEST_MIN_COMMAND_HZ" 'BEGIN { printf "%d", w * r + 0.999999 }')
  min_track=$(awk -v w="$W" -v r="$EDGEFLY_TEST_MIN_TRACKING_HZ" 'BEGIN { printf "%d", w * r + 0.999999 }')
  for f in relay_status.csv loop_timing.csv tracking.csv; do
    [ -s "$dir/$f" ] || { bad "$f missing or empty in $dir"; }
  done

  # --- The window: the last W s of the relay's status stream, which must reach the recording's
  # end (t_s are the relay's own stamps relative to the recorder's start: robot and pod clocks
  # must agree within 1 s).
  local te ws
  te=$(awk -F, 'NR > 1 && ($1 + 0 > m || !n) { m = $1 + 0; n = 1 } END { if (n) printf "%.3f", m; else print "none" }' "$dir/relay_status.csv" 2>/dev/null)
  if [ "${te:-none}" = none ]; then
    bad "no relay/status sample at all: is the relay running on domain and discovery of this release?"
    echo "test-loop: $fails check(s) failed"; return 1
  fi
  if awk -v t="$te" -v d="$D" 'BEGIN { exit !(t >= d - 1.0) }'; then
    ok "relay/status reaches the end of the recording (last sample at $te s of $D s)"
  else
    bad "last relay/status sample at $te s of a $D s recording: the relay stopped publishing, or its clock is more than 1 s off this pod's"
  fi
  ws=$(awk -v t="$te" -v w="$W" 'BEGIN { printf "%.3f", t - w }')
  echo "test-loop: window [$ws, $te] s (the last $W s)"

  # --- Relay state throughout, and accepted commands rising.
  local r n nbad first acc0 acc1 t0 t1
  r=$(awk -F, -v a="$ws" -v b="$te" -v want="$want" 'NR > 1 && $1 + 0 >= a && $1 + 0 <= b {
      n++; if ($2 != want) { nbad++; if (first == "") first = $2 "@" $1 "s" }
      if (n == 1) { acc0 = $4; t0 = $1 } acc1 = $4; t1 = $1 }
      END { printf "%d %d %s %s %s %s %s\n", n, nbad, (first == "" ? "-" : first), acc0 + 0, acc1 + 0, t0 + 0, t1 + 0 }' "$dir/relay_status.csv")
  read -r n nbad first acc0 acc1 t0 t1 <<< "$r"
  if [ "$n" -lt "$min_status" ]; then
    bad "relay state not judged: $n relay/status samples in the window (want >= $min_status = $W s x $EDGEFLY_TEST_MIN_STATUS_HZ Hz)"
  elif [ "$nbad" -gt 0 ]; then
    bad "relay not $want throughout the window: $nbad of $n status samples differ, first $first"
  else
    ok "relay $want throughout the window: all $n status samples (min $min_status)"
  fi
  r=$(awk -v a="$acc0" -v b="$acc1" -v t0="$t0" -v t1="$t1" 'BEGIN { d = t1 - t0; printf "%d %.1f\n", b - a, (d > 0 ? (b - a) / d : -1) }')
  local dacc acc_hz
  read -r dacc acc_hz <<< "$r"
  if [ "$n" -lt 2 ]; then
    bad "accepted commands not judged: fewer than 2 status samples in the window"
  elif awk -v h="$acc_hz" -v m="$EDGEFLY_TEST_MIN_COMMAND_HZ" 'BEGIN { exit !(h >= m) }'; then
    ok "relay accepted $dacc commands in the window: $acc_hz Hz (min $EDGEFLY_TEST_MIN_COMMAND_HZ Hz)"
  else
    bad "relay accepted $dacc commands in the window: $acc_hz Hz (want >= $EDGEFLY_TEST_MIN_COMMAND_HZ Hz)"
  fi

  # --- Commands arriving at the relay (loop timing stamps = arrival on the robot clock): count and
  # the largest gap of consecutive arrivals overlapping the window, including the open gaps from
  # the window's start to the first and from the last to its end.
  local ncmd gap rtt
  r=$(awk -F, 'NR > 1 { print $1 + 0 }' "$dir/loop_timing.csv" 2>/dev/null | sort -g | awk -v a="$ws" -v b="$te" '
      { t = $1 + 0
        if (t >= a && t <= b) n++
        if (t >= a && have && p <= b) { if (t - p > m) m = t - p }   # a pair overlapping the window
        if (t >= a && !have && t - a > m) m = t - a                   # nothing before: open from the start
        p = t; have = 1 }
      END { if (!have) m = b - a; else if (p <= b && b - p > m) m = b - p   # open to the end
            printf "%d %.1f\n", n, m * 1000 }')
  read -r ncmd gap <<< "$r"
  if [ "$ncmd" -lt "$min_cmd" ]; then
    bad "command gap not judged: $ncmd commands arrived at the relay in the window (want >= $min_cmd = $W s x $EDGEFLY_TEST_MIN_COMMAND_HZ Hz)"
  elif awk -v g="$gap" -v m="$EDGEFLY_TEST_MAX_GAP_MS" 'BEGIN { exit !(g <= m) }'; then
    ok "largest command gap $gap ms over $ncmd commands in the window (max $EDGEFLY_TEST_MAX_GAP_MS ms, min $min_cmd commands)"
  else
    bad "largest command gap $gap ms in the window (max $EDGEFLY_TEST_MAX_GAP_MS ms) over $ncmd commands"
  fi

  rtt=$(awk -F, -v a="$ws" -v b="$te" 'NR > 1 && $1 + 0 >= a && $1 + 0 <= b && $7 == $7 + 0 { n++; s += $7; if ($7 + 0 > m) m = $7 + 0 }
      END { if (n) printf "mean %.2f ms, largest %.2f ms over %d commands", s / n, m, n; else print "no samples" }' "$dir/loop_timing.csv" 2>/dev/null)
  echo "test-loop: info RTT in the window (not judged): ${rtt:-no samples}"

  # --- Tracking error.
  local ntr rms emax
  r=$(awk -F, -v a="$ws" -v b="$te" 'NR > 1 && $1 + 0 >= a && $1 + 0 <= b && $8 != "" { n++; s += $8 * $8; if ($8 + 0 > m) m = $8 + 0 }
      END { if (n) printf "%d %.4f %.4f\n", n, sqrt(s / n), m; else print "0 nan nan" }' "$dir/tracking.csv" 2>/dev/null)
  read -r ntr rms emax <<< "${r:-0 nan nan}"
  if [ "$ntr" -lt "$min_track" ]; then
    bad "tracking error not judged: $ntr tracking samples in the window (want >= $min_track = $W s x $EDGEFLY_TEST_MIN_TRACKING_HZ Hz)"
  elif awk -v e="$rms" -v m="$EDGEFLY_TEST_MAX_RMS_M" 'BEGIN { exit !(e <= m) }'; then
    ok "RMS tracking error $rms m over $ntr samples in the window (max $EDGEFLY_TEST_MAX_RMS_M m; largest $emax m)"
  else
    bad "RMS tracking error $rms m over $ntr samples in the window (max $EDGEFLY_TEST_MAX_RMS_M m; largest $emax m)"
  fi

  # --- The components' own endpoints, scraped at the window's start and after the recording.
  local e name t_1 t_2 dt h1 h2 v1 v2 rate what min sp1 sp2 legend want_num
  for e in $mpcs ${relay:+relay=$relay}; do
    name=${e%%=*}
    t_1=$(awk -v n="$name" '$1 == 1 && $2 == n { print $3 }' "$s/times" 2>/dev/null)
    t_2=$(awk -v n="$name" '$1 == 2 && $2 == n { print $3 }' "$s/times" 2>/dev/null)
    if [ -z "$t_1" ] || [ -z "$t_2" ]; then bad "$name: not scraped twice (scrapes/times)"; continue; fi
    dt=$(awk -v a="$t_1" -v b="$t_2" 'BEGIN { printf "%.2f", b - a }')
    h1=$(cat "$s/1-$name.healthz" 2>/dev/null) h2=$(cat "$s/2-$name.healthz" 2>/dev/null)
    if [ "$name" = relay ]; then
      if [ "$h1" = "200 $want" ] && [ "$h2" = "200 $want" ]; then ok "relay /healthz '200 $want' at both scrapes"
      else bad "relay /healthz: '${h1:-nothing}' then '${h2:-nothing}' (want '200 $want' both times)"; fi
      # The state's number from the relay itself: the HELP text of its edgefly_relay_state gauge is
      # the legend "0 WAIT 1 NOMINAL ..." that the build generates from the IDL constants
      # (RelayStatus_Constants::STATE_*), so this script holds no copy of the names.
      legend=$(awk '$1 == "#" && $2 == "HELP" && $3 == "edgefly_relay_state" {
          for (i = 4; i <= NF; i++) printf "%s%s", $i, (i < NF ? " " : ""); exit }' "$s/1-$name.metrics" 2>/dev/null)
      want_num=$(awk -v s="$want" -v l="$legend" 'BEGIN { n = split(l, a, " ");
          for (i = 2; i <= n; i += 2) if (a[i] == s) { print a[i - 1]; exit } print "none" }')
      v1=$(metric edgefly_relay_state "$s/1-$name.metrics") v2=$(metric edgefly_relay_state "$s/2-$name.metrics")
      if [ "$want_num" = none ]; then
        bad "relay edgefly_relay_state not judged: no state $want in the relay's legend ('# HELP edgefly_relay_state ${legend:-...}' missing or without it)"
      elif [ "$v1" = "$want_num" ] && [ "$v2" = "$want_num" ]; then ok "relay edgefly_relay_state $want_num ($want) at both scrapes"
      else bad "relay edgefly_relay_state $v1 then $v2 (want $want_num = $want)"; fi
      v1=$(metric edgefly_relay_commands_accepted_total "$s/1-$name.metrics") v2=$(metric edgefly_relay_commands_accepted_total "$s/2-$name.metrics")
      what="accepted commands" min=$EDGEFLY_TEST_MIN_COMMAND_HZ
    else
      if [ "$h1" = "200 solving" ] && [ "$h2" = "200 solving" ]; then ok "$name /healthz '200 solving' at both scrapes"
      else bad "$name /healthz: '${h1:-nothing}' then '${h2:-nothing}' (want '200 solving' both times)"; fi
      sp1=$(metric edgefly_mpc_safe_plans_total "$s/1-$name.metrics") sp2=$(metric edgefly_mpc_safe_plans_total "$s/2-$name.metrics")
      if [ "$sp1" = none ] || [ "$sp2" = none ]; then bad "$name: edgefly_mpc_safe_plans_total missing from /metrics"
      elif [ "$sp1" = "$sp2" ]; then ok "$name published no hover safe plan between the scrapes (count $sp2)"
      else bad "$name published $(awk -v a="$sp1" -v b="$sp2" 'BEGIN { print b - a }') hover safe plans between the scrapes (solver failures)"; fi
      v1=$(metric edgefly_mpc_solves_total "$s/1-$name.metrics") v2=$(metric edgefly_mpc_solves_total "$s/2-$name.metrics")
      what="solves" min=$EDGEFLY_TEST_MIN_SOLVE_HZ
    fi
    if [ "$v1" = none ] || [ "$v2" = none ]; then
      bad "$name: $what not judged: counter missing from /metrics (HTTP $(cat "$s/1-$name.metrics.code" 2>/dev/null), $(cat "$s/2-$name.metrics.code" 2>/dev/null))"
      continue
    fi
    if ! awk -v d="$dt" 'BEGIN { exit !(d >= 1) }'; then bad "$name: scrapes only $dt s apart (want >= 1 s)"; continue; fi
    rate=$(awk -v a="$v1" -v b="$v2" -v d="$dt" 'BEGIN { printf "%.1f", (b - a) / d }')
    if awk -v r="$rate" -v m="$min" 'BEGIN { exit !(r >= m) }'; then
      ok "$name $what rising: $v1 -> $v2 in $dt s = $rate Hz (min $min Hz)"
    else
      bad "$name $what: $v1 -> $v2 in $dt s = $rate Hz (want >= $min Hz)"
    fi
  done
  [ -n "$mpcs" ] || bad "no MPC endpoint to scrape (EDGEFLY_TEST_MPC is empty)"
  if [ "$fails" -eq 0 ]; then echo "test-loop: PASS"; return 0; fi
  echo "test-loop: $fails check(s) failed"
  return 1
}

if [ "${1:-}" = "--judge" ]; then
  judge "${2:?usage: test-loop.sh --judge RUN_DIR}"
  exit
fi
[ "$#" -gt 0 ] || { echo "usage: test-loop.sh RECORDER-COMMAND... | --judge RUN_DIR" >&2; exit 2; }
out=${EDGEFLY_TEST_OUT:?}
mkdir -p "$out"
lead=$((D - W))
echo "test-loop: recording $EDGEFLY_TEST_VEHICLE for $D s, judging the last $W s; MPC endpoints: ${mpcs:-none}${relay:+; relay: $relay}"
"$@" &
rec=$!
sleep "$lead"
scrape 1 "$out"
wait "$rec"
rc=$?
scrape 2 "$out"
if [ "$rc" -ne 0 ]; then bad "recorder exited $rc"; fi
s=$(find "$out" -maxdepth 2 -name summary.json | head -n 1)
if [ -n "$s" ]; then cat "$s"; echo; else bad "no summary.json under $out"; fi
judge "$out"
