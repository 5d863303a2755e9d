#!/usr/bin/env bash
# Secure discovery under load: edgefly-sec-discovery-stress starts STRESS_PARTICIPANTS (default 8)
# secure participants at once, STRESS_ROUNDS (default 10) times, and every reader must match every
# writer within 15 s. Fast DDS 2.9.1 without edgefly's auth guard left one to three pairs of
# participants unmatched for good in 20 of 30 rounds here (EDGEFLY_FASTDDS_AUTH_GUARD=off;
# docs/security.md, "Secure discovery"); with it, in none of 30. The positive control is in the summary: guard=on and
# guard_calls > 0 (Fast DDS's own calls went through the guard), and every round complete.
# Each round then has every participant create STRESS_CHURN (default 20) more readers at once while
# the others' protected discovery traffic arrives: the guard's second lock (a reader's crypto handle
# registered exclusive of the receive threads' decoding, docs/security.md) must neither deadlock
# nor let the process crash.
# The churned readers must all match (and every writer all of them) before the round is torn down:
# tearing down with their discovery in flight runs into Fast DDS 2.9.1 defects that edgefly does not
# guard (docs/security.md, "Tearing down under discovery load"). Each participant deleted makes the
# others run SecurityManager::remove_participant, whose deadlock the guard removes ("A deadlock on
# leaving"): the summary's deferred > 0 shows that path went through the guard. The tool's watchdog
# names a phase that hung and prints the stacks.
# Exit 0 pass, 1 FAIL.
source "$(dirname "$0")/lib.sh"
rounds="${STRESS_ROUNDS:-10}"
pki=$(make_pki)
out="$work/stress.out"
# The watchdog's control: a phase made to outlast --hang-s is reported, and this script's check sees it.
rc=0
timeout 60 edgefly-sec-discovery-stress --pki "$pki" --participants 2 --rounds 1 --timeout 1 --hang-s 2 --stall-s 30 \
  --domain-id 70 > "$work/stall.out" 2>&1 || rc=$?
stalled=$(grep -m1 -o "stress: HUNG: round 0 did not finish its phase 'stall'" "$work/stall.out") && [ "$rc" = 3 ] ||
  { cat "$work/stall.out"; fail "the watchdog did not report a phase held past --hang-s (exit $rc)"; }
ok "watchdog control: ${stalled#stress: } (exit 3)"
rc=0
timeout 300 edgefly-sec-discovery-stress --pki "$pki" --participants "${STRESS_PARTICIPANTS:-8}" --rounds "$rounds" \
  --churn "${STRESS_CHURN:-20}" --hang-s 45 --domain-id 70 > "$out" 2>&1 || rc=$?
cat "$out"
hung=$(grep -m1 -o 'stress: HUNG: .*' "$out") && fail "${hung#stress: } (exit $rc)"
grep -q '^\*\*\* fatal signal' "$out" && fail "the stress tool crashed ($(grep -m1 -o 'fatal signal [A-Z]*' "$out"), exit $rc): its stack is above"
summary=$(grep -o 'stress summary: .*' "$out") || fail "no summary line (exit $rc)"
value() { summary_field "$summary" "$1"; }
[ "$(value guard)" = on ] && [ "$(value guard_calls)" -gt 0 ] ||
  fail "the auth guard is not on Fast DDS's call path: $summary"
ok "auth guard on Fast DDS's call path: $(value guard_calls) calls"
[ "$(value deferred)" -gt 0 ] ||
  fail "no leaving participant's authentication info went through the guard (deferred=0): $summary"
ok "leaving participants' authentication infos destroyed after remove_participant's lock: $(value deferred)"
[ "$rc" = 0 ] && [ "$(value complete)" = "$rounds" ] ||
  fail "secure discovery left reader/writer pairs unmatched: $summary"
ok "every round complete: $summary"
