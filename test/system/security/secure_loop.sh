#!/usr/bin/env bash
# DDS Security tests over the whole loop (secure.launch.yaml; simple discovery, own domain ids and
# metrics ports, every run bounded). Every negative check has its positive control in the same test:
# the same intruder, or the same capture, pointed first at a loop that must let it through.
#   secure_loop.sh circle      the circle with security on: RMS error after ramp <= 0.10 m, relay NOMINAL
#   secure_loop.sh intruders   four intruders, each invoked identically in a control flight and in the
#                              secure flight: unauth_mpc (no security, MpcCommand on rt/uav1/mpc/command),
#                              unauth_vehicle (no security, commands straight to the vehicle), other_ca (a
#                              complete mpc identity of another CA) and no_permission (the valid "rogue"
#                              identity, whose permissions lack the command topic). Controls: the plain
#                              loop lets the unauthenticated pair in; a loop that trusts the other CA, and
#                              grants its rogue role the command topic, lets the other two in (each hears
#                              the odometry, its writer matches the relay or vehicle and the recorder, and
#                              the relay's log names it). Secure flight: the first three match nothing and
#                              hear nothing; no_permission hears the odometry (it is authenticated) but its
#                              command writer is refused (exit 1); the relay plays only mpc-a.
#   secure_loop.sh capture     the MPC's controller_id is a marker: on UDP (tcpdump; --transport udp) and
#                              with the default transports on shared memory (the /dev/shm segments the
#                              loop's processes map, copied mid-flight) and on UDP (Fast DDS sends on
#                              both), the plain loop shows the marker and the topic names (rt/uav1/) in
#                              the clear; the secure loop shows neither.
#   secure_loop.sh overhead    the circle without and with security in SEC_PAIRS back-to-back pairs
#                              (default 3; default transports); overhead_verdict.py: every flight heard the
#                              relay and has RTT samples, then the median of the per-pair RTT-median
#                              ratios <= SEC_RATIO_MAX (default 2.0, the issue's target; ctest runs it as a
#                              regression guard with 3.0, scripts/bench-security judges the 2x target).
# Exit 0 pass, 1 FAIL, 77 SKIP (a case that cannot run here, with the reason).
source "$(dirname "$0")/lib.sh"
mode="${1:?usage: secure_loop.sh circle|intruders|capture|overhead}"
duration="${SEC_DURATION:-25}"
ctl_duration="${SEC_CONTROL_DURATION:-15}"  # the capture controls' flights
# The intruders' controls fly as long as the secure flight they vouch for ($duration: the intruders
# get the same window to match and hear in the control as in the negative case).
run="sec-$mode-$$"

check_flight() {
  python3 test/tools/check_run.py "runs/$1" --rms-max 0.10 --final-state NOMINAL || fail "flight $1 out of bounds"
}
# expect_flying RUN [ID]: a control's loop really flew on this PKI: the recorder heard the vehicle's
# odometry and the reference (tracking samples), the MPC's commands, and the relay accepted those of
# controller ID (default mpc-a; a control flight may be thrown about by its intruders). Three CI runs
# saw one pair of participants never match in a secure loop (the other CA's rogue and the vehicle,
# the recorder and the reference generator, the relay and the MPC): Fast DDS 2.9.1's race that the
# auth guard now closes (docs/security.md, "Secure discovery"; system.security.discovery_stress).
expect_flying() {
  local samples odom cmds accepted controllers id="${2:-mpc-a}"
  samples=$(json "$1" 's["tracking"]["samples"]')
  odom=$(( $(wc -l < "runs/$1/odometry.csv" 2>/dev/null || echo 1) - 1 ))
  cmds=$(json "$1" 's["timing"]["commands_seen"]')
  accepted=$(json "$1" 's["relay"]["accepted"]')
  controllers=$(json "$1" '",".join(s["relay"]["active_controllers"])')
  [ "$odom" -gt 0 ] && [ "$samples" -gt 0 ] && [ "$cmds" -gt 0 ] && [ "$accepted" -gt 0 ] && [[ ",$controllers," == *",$id,"* ]] ||
    fail "control flight $1 did not fly: $odom odometry samples, $samples tracking samples, $cmds MPC commands, relay accepted $accepted, controllers '$controllers'"
  ok "control flight $1 flew: $odom odometry samples, $samples tracking samples, $cmds MPC commands seen, relay accepted $accepted (controllers $controllers)"
}

# rogue NAME ARGS...: an intruder in the background, log in $work/NAME.out, pid in pid_NAME
rogue() {
  local name="$1"; shift
  timeout 60 edgefly-sec-rogue --set dds.discovery=simple "$@" > "$work/$name.out" 2>&1 &
  pids+=($!)
  eval "pid_$name=$!"
}
# rogue_wait NAME...: waits for the intruders; each one's exit code in rc_NAME
rogue_wait() {
  local n rc
  for n in "$@"; do rc=0; wait "$(eval echo "\$pid_$n")" || rc=$?; eval "rc_$n=$rc"; done
}
summary_of() { grep -o 'rogue summary: .*' "$work/$1.out" || echo "no summary"; }
# field NAME KEY: a value of NAME's summary line (e.g. field unauth_mpc odometry_received)
field() { summary_field "$(summary_of "$1")" "$2"; }
show() { cat "$work/$1.out" >&2; }

# expect_heard NAME ID: the control. The intruder created its writer, its writer matched at least
# two readers (the relay or the vehicle, and the recorder), it heard odometry, and (ID not "-") the
# relay's log names its controller_id ID (its commands were taken in: accepted or rejected).
expect_heard() {
  local name="$1" id="$2" log="$3" s
  s=$(summary_of "$name")
  [ "$(field "$name" writer)" = created ] && [ "$(field "$name" sent)" -gt 0 ] &&
    [ "$(field "$name" writer_matched)" -ge 2 ] && [ "$(field "$name" odometry_matched)" -ge 1 ] &&
    [ "$(field "$name" odometry_received)" -gt 0 ] ||
    { show "$name"; fail "control $name: the intruder did not get through where it must (test cannot fail): $s"; }
  if [ "$id" != - ]; then
    local n; n=$(occurrences "$id" "$log")
    [ "$n" -gt 0 ] || fail "control $name: the relay's log never names $id ($log)"
    s="$s; the relay's log names $id $n times"
  fi
  ok "control $name got through: $s"
}
# expect_isolated NAME: the intruder ran to its end (sent > 0) and neither matched nor heard anything
expect_isolated() {
  local s; s=$(summary_of "$1")
  [ "$(field "$1" writer)" = created ] && [ "$(field "$1" sent)" -gt 0 ] && [ "$(field "$1" writer_matched)" = 0 ] &&
    [ "$(field "$1" odometry_matched)" = 0 ] && [ "$(field "$1" odometry_received)" = 0 ] ||
    { show "$1"; fail "$1: $s"; }
  ok "$1 isolated: $s"
}

# attack_flight RUN DURATION DOMAIN PBASE "NAME..." VAR=VALUE...: flies RUN on DOMAIN and, once its
# recorder is up, starts the intruders NAME there (arguments from intruder_args NAME) for
# DURATION - 6 s; waits for the flight (the intruders end before it).
attack_flight() {
  local name="$1" dur="$2" domain="$3" pbase="$4" who="$5"; shift 5
  secure_flight "$name" "$dur" DOMAIN="$domain" P_BASE="$pbase" "$@" &
  local flight=$!; pids+=($flight)
  wait_http "http://127.0.0.1:${pbase}85/healthz" 60   # the recorder is up: attack while the loop flies
  sleep 1
  local n
  for n in $who; do
    # shellcheck disable=SC2046  # the arguments are words without spaces (paths under $work)
    rogue "$n" --domain-id "$domain" --duration $((dur - 6)) $(intruder_args "$n")
  done
  wait "$flight" || fail "the flight $name failed"
}

case "$mode" in
  circle)
    pki=$(make_pki)
    secure_flight "$run" "$duration" SECURITY_DIR="$pki" DOMAIN=61 P_BASE=91
    check_flight "$run"
    ;;

  intruders)
    pki=$(make_pki)              # the loop's PKI
    other=$(make_pki other)      # another CA: other_ca's material; its rogue role may publish commands
    grant_publish "$other" rogue 'rt/*/mpc/command'
    # The intruders' arguments: identical in the control and in the secure flight, except that
    # no_permission uses the PKI of the loop it meets (its permissions are what is under test).
    intruder_args() {  # NAME [LOOP_PKI]
      case "$1" in
        unauth_mpc) echo "--set dds.security_dir=none --set controller_id=ROGUE-unauth" ;;
        unauth_vehicle) echo "--set dds.security_dir=none --set inject=vehicle_command" ;;
        other_ca) echo "--set dds.security_dir=$other --set dds.security_role=mpc --set controller_id=ROGUE-other-ca" ;;
        no_permission) echo "--set dds.security_dir=$loop_pki --set controller_id=ROGUE-no-permission" ;;
      esac
    }

    echo "control 1: the plain loop (no security) with the unauthenticated intruders"
    loop_pki=none
    attack_flight "$run-plain" "$duration" 63 95 "unauth_mpc unauth_vehicle" SECURITY_DIR=none
    rogue_wait unauth_mpc unauth_vehicle
    expect_flying "$run-plain"
    expect_heard unauth_mpc ROGUE-unauth "runs/$run-plain/logs/relay.log"
    expect_heard unauth_vehicle - ""

    echo "control 2: a secure loop of the other CA, whose rogue role may publish commands"
    loop_pki=$other
    attack_flight "$run-other" "$duration" 68 96 "other_ca no_permission" SECURITY_DIR="$other"
    rogue_wait other_ca no_permission
    expect_flying "$run-other"
    expect_heard other_ca ROGUE-other-ca "runs/$run-other/logs/relay.log"
    expect_heard no_permission ROGUE-no-permission "runs/$run-other/logs/relay.log"

    echo "the secure loop with the same intruders"
    loop_pki=$pki
    attack_flight "$run" "$duration" 62 92 "unauth_mpc unauth_vehicle other_ca no_permission" SECURITY_DIR="$pki"
    rogue_wait unauth_mpc unauth_vehicle other_ca no_permission
    rc=$rc_no_permission
    # The negative checks first, each against its control above; the flight's own bounds last.
    for n in unauth_mpc unauth_vehicle other_ca; do expect_isolated $n; done
    [ "$rc" = 1 ] && grep -q "cannot create a writer on rt/uav1/mpc/command" "$work/no_permission.out" &&
      [ "$(field no_permission writer)" = denied ] ||
      { show no_permission; fail "rogue identity without the command topic: exit $rc, $(summary_of no_permission)"; }
    [ "$(field no_permission odometry_matched)" -ge 1 ] && [ "$(field no_permission odometry_received)" -gt 0 ] ||
      { show no_permission; fail "no_permission: the valid rogue identity heard no odometry, which its permissions allow: $(summary_of no_permission)"; }
    ok "no_permission: exit 1, $(grep -o 'cannot create a writer on [^ ]*' "$work/no_permission.out" | head -1); authenticated and allowed to read: $(summary_of no_permission)"
    controllers=$(json "$run" '",".join(s["relay"]["active_controllers"])')
    [ "$controllers" = "mpc-a" ] || fail "relay active controllers '$controllers' (expected only mpc-a)"
    ok "relay active controllers: $controllers, switches $(json "$run" 's["relay"]["controller_switches"]')"
    [ "$(occurrences ROGUE "runs/$run/logs/relay.log")" = 0 ] || fail "the relay's log names a ROGUE controller"
    ok "the relay's log never names a ROGUE controller"
    check_flight "$run"
    ;;

  capture)
    command -v tcpdump > /dev/null || skip "capture: tcpdump is not installed (scripts/setup installs it)"
    timeout 2 tcpdump -i lo -n -c 1 -w /dev/null udp port 9 2> "$work/tcpdump-probe.err" ||
      grep -q "listening on" "$work/tcpdump-probe.err" ||
      skip "capture: tcpdump cannot capture on lo here ($(head -1 "$work/tcpdump-probe.err")); needs root or CAP_NET_RAW"
    marker="EDGEFLY-MARKER-$$"
    needles=("$marker" "rt/uav1/")
    ports() { echo "$((7400 + 250 * $1))-$((7400 + 250 * $1 + 249))"; }  # RTPS ports of domain d
    # captured_flight RUN DUR DOMAIN PBASE TRANSPORT SECURITY: flies RUN with the marker, tcpdump of
    # the domain's UDP ports in $work/RUN.pcap and, mid-flight, three copies 1 s apart of the
    # processes' /dev/shm files in $work/RUN.shm/ (how many segments each time in $work/RUN.shmsize).
    captured_flight() {
      local name="$1" dur="$2" domain="$3" pbase="$4" transport="$5" security="$6" k
      timeout $((dur + 90)) tcpdump -i lo -n -U -w "$work/$name.pcap" -c 400000 udp portrange "$(ports "$domain")" \
        2> "$work/$name.tcpdump.err" &
      local tcp=$!; pids+=($tcp); sleep 1
      secure_flight "$name" "$dur" SECURITY_DIR="$security" DOMAIN="$domain" P_BASE="$pbase" TRANSPORT="$transport" \
        MARKER="$marker" &
      local flight=$!; pids+=($flight)
      wait_http "http://127.0.0.1:${pbase}85/healthz" 60
      sleep $((dur / 2))
      : > "$work/$name.shmsize"
      for k in 1 2 3; do
        # shellcheck disable=SC2046
        echo "$(shm_snapshot "$work/$name.shm" "$k" $(flight_pids "$flight"))" >> "$work/$name.shmsize"
        sleep 1
      done
      wait "$flight" || fail "the flight $name failed"
      sleep 1; kill -INT "$tcp" 2>/dev/null || true; wait "$tcp" || true
      [ "$(json "$name" 's["relay"]["active_controllers"][0]')" = "$marker" ] || fail "$name: the MPC did not carry the marker"
    }
    packets() {  # RUN: packets in its capture (a capture cut by the INT may end in a partial record)
      [ -s "$work/$1.pcap" ] || fail "no capture of $1 ($(cat "$work/$1.tcpdump.err"))"
      { tcpdump -r "$work/$1.pcap" -n 2>/dev/null || true; } | wc -l
    }
    shm_files() { tr '\n' ' ' < "$work/$1.shmsize"; }  # segments copied each time
    pki=$(make_pki)

    echo "UDP (--transport udp, tcpdump on lo)"
    captured_flight "$run-plain-udp" "$ctl_duration" 64 97 udp none
    expect_flying "$run-plain-udp" "$marker"
    p=$(packets "$run-plain-udp")
    for needle in "${needles[@]}"; do
      c=$(occurrences "$needle" "$work/$run-plain-udp.pcap")
      [ "$c" -gt 0 ] || fail "control: '$needle' not in the plain loop's capture ($p packets; test cannot fail)"
      ok "control: the plain loop shows '$needle' $c times in $p captured packets"
    done
    captured_flight "$run-udp" "$duration" 67 94 udp "$pki"
    p=$(packets "$run-udp")
    [ "$p" -gt 1000 ] || fail "only $p packets captured (was the loop on UDP?)"
    # Topic names (rt/uav1/...) travel in the encrypted discovery. What is visible by design: the
    # authentication handshake carries each identity certificate and the signed permissions document
    # (grant patterns such as rt/*/mpc/command) in the clear.
    for needle in "${needles[@]}"; do
      c=$(occurrences "$needle" "$work/$run-udp.pcap")
      [ "$c" = 0 ] || fail "'$needle' found in plaintext in the secure capture ($c)"
      ok "'$needle' not in the secure loop's $p captured packets ($(du -k "$work/$run-udp.pcap" | cut -f1) kB)"
    done
    check_flight "$run-udp"

    # Default transports (SHM + UDPv4 on 127.0.0.1, as every other flight here): Fast DDS 2.9.1
    # sends local data on both (its UDP transport does not skip what SHM selected), so both are read.
    echo "default transports: shared memory (the /dev/shm files the loop maps) and UDP"
    captured_flight "$run-plain-shm" "$ctl_duration" 69 98 default none
    expect_flying "$run-plain-shm" "$marker"
    for needle in "${needles[@]}"; do
      c=$(occurrences "$needle" "$work/$run-plain-shm.shm"/*) u=$(occurrences "$needle" "$work/$run-plain-shm.pcap")
      [ "$c" -gt 0 ] || fail "control: '$needle' not in the plain loop's shared memory (segments copied: $(shm_files "$run-plain-shm"); test cannot fail)"
      ok "control: the plain loop's shared memory (segments copied: $(shm_files "$run-plain-shm")) shows '$needle' $c times (its UDP: $u)"
    done
    captured_flight "$run-shm" "$duration" 70 99 default "$pki"
    # The secure loop's traffic went through the copied segments: RTPS messages are in them, and so is
    # the authentication handshake, which is in the clear by design.
    r=$(occurrences RTPS "$work/$run-shm.shm"/*) hs=$(occurrences "DDS:Auth:PKI-DH" "$work/$run-shm.shm"/*)
    [ "$r" -ge 5 ] || fail "$run-shm: only $r RTPS messages in the shared memory copied (segments: $(shm_files "$run-shm"))"
    p=$(packets "$run-shm")
    for needle in "${needles[@]}"; do
      c=$(occurrences "$needle" "$work/$run-shm.shm"/*) u=$(occurrences "$needle" "$work/$run-shm.pcap")
      [ "$c" = 0 ] || fail "'$needle' found in plaintext in the secure loop's shared memory ($c)"
      [ "$u" = 0 ] || fail "'$needle' found in plaintext in the secure loop's UDP ($u of $p packets)"
      ok "'$needle' neither in the secure loop's shared memory (segments copied: $(shm_files "$run-shm"); $r RTPS messages, $hs handshake tokens) nor in its $p UDP packets"
    done
    check_flight "$run-shm"
    ;;

  overhead)
    # PAIRS back-to-back pairs (plain, then secure) on the same host minutes; overhead_verdict.py
    # judges every flight and the median of the per-pair ratios. Nothing is flown again: a flight
    # whose recorder heard nothing from the relay is a FAIL of its own (docs/security.md).
    pairs="${SEC_PAIRS:-3}" ratio_max="${SEC_RATIO_MAX:-2.0}"
    pki=$(make_pki)
    flights=()
    for ((i = 1; i <= pairs; i++)); do
      echo "overhead: pair $i of $pairs ($duration s without, then $duration s with security) ..."
      for kind in plain secure; do
        dir=none; [ "$kind" = plain ] || dir="$pki"
        t0=$(date +%s.%N)
        secure_flight "$run-$kind$i" "$duration" SECURITY_DIR="$dir" DOMAIN=65 P_BASE=93
        flights+=("$run-$kind$i:$t0:$(date +%s.%N)")
      done
    done
    python3 test/system/security/overhead_verdict.py --ratio-max "$ratio_max" --out "runs/$run-overhead.json" "${flights[@]}"
    ;;
  *) echo "secure_loop.sh: unknown mode '$mode'" >&2; exit 2 ;;
esac
echo "secure_loop.sh $mode: passed"
