#!/usr/bin/env bash
# DDS Security tests over the whole loop (secure.launch.yaml; simple discovery, own domain ids and
# metrics ports, every run bounded):
#   secure_loop.sh circle      the circle with security on: RMS error after ramp <= 0.10 m, relay NOMINAL
#   secure_loop.sh intruders   the same flight while intruders attack: an unauthenticated participant
#                              (commands to the MPC topic and to the vehicle), one with another CA's
#                              material, and the valid "rogue" identity without the command topic.
#                              They receive nothing, inject nothing, the rogue cannot create its writer.
#                              Control first: without security the same intruder reaches the relay.
#   secure_loop.sh capture     tcpdump of the UDP traffic (--transport udp: shared memory is not on
#                              the wire): the MPC's controller_id marker and the topic names
#                              (rt/uav1/...) never appear in plaintext. Control first: without security the marker is in the capture.
#   secure_loop.sh overhead    the circle without and with security in SEC_PAIRS back-to-back pairs
#                              (default 3; default transports): RTT and CPU of each flight; the median
#                              of the per-pair RTT-median ratios <= SEC_RATIO_MAX (default 2.0, the
#                              issue's target; ctest runs it as a regression guard with 3.0, and
#                              scripts/bench-security is the benchmark that judges the 2x target).
source "$(dirname "$0")/lib.sh"
mode="${1:?usage: secure_loop.sh circle|intruders|capture|overhead}"
duration="${SEC_DURATION:-25}"
run="sec-$mode-$$"

check_flight() {
  python3 test/tools/check_run.py "runs/$1" --rms-max 0.10 --final-state NOMINAL || fail "flight $1 out of bounds"
}

# rogue NAME ARGS...: an intruder in the background, log in $work/NAME.out
rogue() {
  local name="$1"; shift
  timeout 60 edgefly-sec-rogue --set dds.discovery=simple "$@" > "$work/$name.out" 2>&1 &
  pids+=($!)
  eval "pid_$name=$!"
}
summary_of() { grep -o 'rogue summary: .*' "$work/$1.out" || echo "no summary"; }
expect_isolated() {  # NAME: the intruder ran to its end and neither received nor matched anything
  local s; s=$(summary_of "$1")
  [[ "$s" == *"odometry_received=0 writer_matched=0"* ]] || { cat "$work/$1.out" >&2; fail "$1: $s"; }
  ok "$1 isolated: $s"
}

# The insecure control of intruders/capture: a plain relay and the rogue on domain $1, UDP only.
# Prints the relay's accepted+rejected command count after the rogue has sent for ~6 s.
insecure_control() {
  local domain="$1" port="$2"; shift 2
  edgefly-command-relay --config bringup/uav1/command_relay.yaml --domain-id "$domain" --transport udp \
    --set dds.discovery=simple --set dds.security_dir=none --metrics-port "$port" --duration 20 > "$work/ctl-relay.out" 2>&1 &
  local relay=$!; pids+=($relay)
  wait_http "http://127.0.0.1:$port/healthz" 20
  timeout 30 edgefly-sec-rogue --domain-id "$domain" --transport udp --set dds.discovery=simple \
    --set dds.security_dir=none --duration 6 "$@" > "$work/ctl-rogue.out" 2>&1 || true
  local n
  n=$(( $(metric "http://127.0.0.1:$port/metrics" edgefly_relay_commands_accepted_total) +
        $(metric "http://127.0.0.1:$port/metrics" edgefly_relay_commands_rejected_total) ))
  kill "$relay" 2>/dev/null || true
  echo "$n"
}

case "$mode" in
  circle)
    pki=$(make_pki)
    secure_flight "$run" "$duration" SECURITY_DIR="$pki" DOMAIN=61 P_BASE=91
    check_flight "$run"
    ;;

  intruders)
    n=$(insecure_control 63 9294)
    [ "$n" -gt 0 ] || fail "control: without security the relay saw none of the rogue's commands (test cannot fail)"
    ok "control: without security the relay took $n of the rogue's commands"
    pki=$(make_pki)
    secure_flight "$run" "$duration" SECURITY_DIR="$pki" DOMAIN=62 P_BASE=92 &
    flight=$!; pids+=($flight)
    wait_http "http://127.0.0.1:9284/healthz" 60   # the relay is up: attack while the loop flies
    sleep 3
    d=$((duration - 8))
    rogue unauth_mpc --domain-id 62 --set dds.security_dir=none --duration $d
    rogue unauth_vehicle --domain-id 62 --set dds.security_dir=none --set inject=vehicle_command --duration $d
    rogue other_ca --domain-id 62 --set dds.security_dir="$pki/other_ca" --set dds.security_role=mpc --duration $d
    rc=0
    timeout 60 edgefly-sec-rogue --domain-id 62 --set dds.discovery=simple --set dds.security_dir="$pki" \
      --duration $d > "$work/no_permission.out" 2>&1 || rc=$?
    wait "$flight" || fail "the secure flight failed"
    for n in unauth_mpc unauth_vehicle other_ca; do wait "$(eval echo \$pid_$n)" || true; done
    check_flight "$run"
    [ "$rc" = 1 ] && grep -q "cannot create a writer on rt/uav1/mpc/command" "$work/no_permission.out" ||
      { cat "$work/no_permission.out" >&2; fail "rogue identity without the command topic: exit $rc"; }
    ok "rogue identity (valid certificate, no command permission): exit 1, $(grep -o 'cannot create a writer on [^ ]*' "$work/no_permission.out")"
    for n in unauth_mpc unauth_vehicle other_ca; do expect_isolated $n; done
    controllers=$(json "$run" '",".join(s["relay"]["active_controllers"])')
    [ "$controllers" = "mpc-a" ] || fail "relay active controllers '$controllers' (expected only mpc-a)"
    ok "relay active controllers: $controllers, switches $(json "$run" 's["relay"]["controller_switches"]')"
    ! grep -q ROGUE "runs/$run/logs/relay.log" || fail "the relay saw a ROGUE command"
    ok "relay log never mentions ROGUE"
    ;;

  capture)
    marker="EDGEFLY-MARKER-$$"
    # RTPS ports of domain d: 7400 + 250 d ... + 249
    ports() { echo "$((7400 + 250 * $1))-$((7400 + 250 * $1 + 249))"; }
    timeout 40 tcpdump -i lo -n -U -w "$work/plain.pcap" -c 50000 udp portrange "$(ports 64)" 2> "$work/tcpdump-plain.err" &
    tcp=$!; pids+=($tcp); sleep 1
    n=$(insecure_control 64 9295 --set controller_id="$marker")
    sleep 1; kill -INT "$tcp" 2>/dev/null || true; wait "$tcp" || true
    hits=$(grep -a -c -- "$marker" "$work/plain.pcap" || true)
    [ "$hits" -gt 0 ] || fail "control: marker not found in the plaintext capture ($n commands; test cannot fail)"
    ok "control: without security the marker is in $hits captured packets-lines"
    pki=$(make_pki)
    timeout $((duration + 60)) tcpdump -i lo -n -U -w "$work/secure.pcap" -c 400000 udp portrange "$(ports 67)" 2> "$work/tcpdump.err" &
    tcp=$!; pids+=($tcp); sleep 1
    secure_flight "$run" "$duration" SECURITY_DIR="$pki" DOMAIN=67 P_BASE=94 TRANSPORT=udp MARKER="$marker"
    kill -INT "$tcp" 2>/dev/null || true; wait "$tcp" || true
    check_flight "$run"
    packets=$(tcpdump -r "$work/secure.pcap" -n 2>/dev/null | wc -l)
    [ "$packets" -gt 1000 ] || fail "only $packets packets captured (was the loop on UDP?)"
    [ "$(json "$run" 's["relay"]["active_controllers"][0]')" = "$marker" ] || fail "the MPC did not carry the marker"
    # Topic names (rt/uav1/...) travel in the encrypted discovery. What is visible by design: the
    # authentication handshake carries each identity certificate and the signed permissions document
    # (grant patterns such as rt/*/mpc/command) in the clear.
    for needle in "$marker" "rt/uav1/"; do
      c=$(grep -a -c -- "$needle" "$work/secure.pcap" || true)
      [ "$c" = 0 ] || fail "'$needle' found in plaintext in the secure capture ($c)"
      ok "'$needle' not in the $packets captured packets ($(du -k "$work/secure.pcap" | cut -f1) kB)"
    done
    ;;

  overhead)
    # PAIRS back-to-back pairs (plain, then secure) on the same host minutes; the verdict is the
    # median of the per-pair ratios, so one pair caught by a burst of host load does not decide it.
    pairs="${SEC_PAIRS:-3}" ratio_max="${SEC_RATIO_MAX:-2.0}"
    pki=$(make_pki)
    runs=()
    # One pair may be flown again, once per test, if the secure recorder heard nothing at all from the
    # relay. Seen once, in a CI run (in none of 22 local secure flights): the vehicle flew, but the
    # recorder's and the relay's participants never completed discovery or the handshake. That is a
    # lost measurement, not an overhead, and it is printed; a second one fails the test.
    fly_pair() {  # TAG: without, then with security
      echo "overhead: pair $1 of $pairs ($duration s without, then $duration s with security) ..."
      secure_flight "$run-plain$1" "$duration" SECURITY_DIR=none DOMAIN=65 P_BASE=93
      secure_flight "$run-secure$1" "$duration" SECURITY_DIR="$pki" DOMAIN=65 P_BASE=93
    }
    reflown=0
    for ((i = 1; i <= pairs; i++)); do
      tag=$i
      fly_pair "$tag"
      if [ "$reflown" = 0 ] && [ "$(json "$run-secure$tag" 's["relay"]["final_state"]')" = NONE ]; then
        echo "overhead: pair $tag: the secure recorder heard nothing from the relay in $duration s; its warnings:"
        grep -E "warn|error" "runs/$run-secure$tag/logs/recorder.log" | head -5 || true
        echo "overhead: flying pair $i again (allowed once per test)"
        reflown=1 tag="${i}b"
        fly_pair "$tag"
      fi
      check_flight "$run-secure$tag"
      runs+=("$run-plain$tag" "$run-secure$tag")
    done
    out="runs/$run-overhead.json"
    python3 - "$out" "$ratio_max" "${runs[@]}" <<'PY'
import json, statistics, sys
out, ratio_max, runs = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
def row(run):
    s = json.load(open(f"runs/{run}/summary.json"))
    r = s["timing"]["rtt_ms"]
    cpu = {k: round(v["total_pct"], 1) for k, v in s["cpu"].items() if isinstance(v, dict)}
    return {"run": run, "rtt_median_ms": r["median"], "rtt_p99_ms": r["p99"],
            "rms_error_m": s["tracking"]["rms_error_after_ramp_m"], "cpu_pct": cpu}
pairs = [(row(runs[i]), row(runs[i + 1])) for i in range(0, len(runs), 2)]
ratios = [sec["rtt_median_ms"] / plain["rtt_median_ms"] for plain, sec in pairs]
ratio = statistics.median(ratios)
json.dump({"pairs": [{"plain": p, "secure": s, "rtt_median_ratio": r} for (p, s), r in zip(pairs, ratios)],
           "rtt_median_ratio": ratio, "ratio_max": ratio_max}, open(out, "w"), indent=1)
print("| pair | security | RTT median [ms] | RTT p99 [ms] | RMS err [m] | CPU % mpc / relay / vehicle | ratio |")
print("|---|---|---|---|---|---|---|")
for n, ((plain, sec), r) in enumerate(zip(pairs, ratios), 1):
    for label, x in (("off", plain), ("on", sec)):
        c = x["cpu_pct"]
        print(f"| {n} | {label} | {x['rtt_median_ms']:.2f} | {x['rtt_p99_ms']:.2f} | {x['rms_error_m']:.4f} | "
              f"{c.get('edgefly-mpc')} / {c.get('edgefly-command-relay')} / {c.get('edgefly-state-publisher')} | "
              f"{f'{r:.2f}' if label == 'on' else ''} |")
print(f"RTT median ratio secure/plain, median of {len(ratios)} pairs: {ratio:.2f} "
      f"(per pair {', '.join(f'{r:.2f}' for r in ratios)}; bound <= {ratio_max:g}); written to {out}")
sys.exit(0 if ratio <= ratio_max else 1)
PY
    ;;
  *) echo "secure_loop.sh: unknown mode '$mode'" >&2; exit 2 ;;
esac
echo "secure_loop.sh $mode: passed"
