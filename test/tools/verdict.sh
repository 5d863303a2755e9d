# shellcheck shell=bash
# Sourced by the timed test scripts: the exit protocol of a test (test/tools/timed_test.py) for a
# script that runs several verdicts or commands.
#   0 pass, 1 FAIL, 3 STALL (every failure a timing check overlapping a measured host stall), 77 SKIP.
# verdict_worst A B: the combined code of two results (any FAIL wins, then STALL, then pass); a code
# outside the protocol (a crash, a launcher's own exit 3, a timeout's 124) is a FAIL.
verdict_worst() {
  local a=$1 b=$2
  case "$a" in 0|1|3) ;; *) a=1 ;; esac
  case "$b" in 0|1|3) ;; *) b=1 ;; esac
  if [ "$a" = 1 ] || [ "$b" = 1 ]; then echo 1; elif [ "$a" = 3 ] || [ "$b" = 3 ]; then echo 3; else echo 0; fi
}
# run_or_fail WHAT CMD...: runs a command that is not a verdict (a launcher, a set-up step); any
# non-zero exit is a FAIL (exit 1), never mistaken for STALL (edgefly-launch exits 3 when a process died).
run_or_fail() {
  local what=$1; shift
  local rc=0
  "$@" || rc=$?
  if [ "$rc" -ne 0 ]; then echo "FAIL: $what exited $rc"; exit 1; fi
}
