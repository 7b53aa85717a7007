#!/bin/sh
# check-result.sh RESULTS CASE: the outcome of one case of the VM run
# (run-vm.sh): 0 PASS, 1 FAIL or missing from a finished run, 77 when the
# VM did not run here (no RESULTS file).
[ -f "$1" ] || { echo "SKIP: the test VM did not run (see hw.vm)"; exit 77; }
line=$(grep -E "^(PASS|FAIL) $2( |:|$)" "$1" | head -1)
[ -n "$line" ] || { echo "FAIL: $2 not reported by the guest"; cat "$1"; exit 1; }
echo "$line"
case $line in PASS*) exit 0 ;; *) grep '^FAIL hw.guest_complete' "$1"; exit 1 ;; esac
