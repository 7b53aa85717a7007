#!/bin/sh
# viewer command tests: cmd_test.sh CASE STATION FIXTURE_TOOL WORKDIR [SRCDIR]
# Runs `station view` / `station edit-boundary` on the fixture models and
# checks exit codes, messages and the files written.
set -u
case_name=$1 station=$2 fixture=$3 work=$4 src=${5:-}
dir=$work/$case_name
rm -rf "$dir" && mkdir -p "$dir" || exit 1
"$fixture" "$dir" || { echo "fixture failed"; exit 1; }
cd "$dir" || exit 1

fail() { echo "FAIL: $*"; exit 1; }
# expect CODE CMD...: run, keep stderr in err.txt, check the exit code.
expect() {
	want=$1; shift
	"$@" >out.txt 2>err.txt
	got=$?
	cat err.txt
	[ "$got" = "$want" ] || fail "exit $got, expected $want: $*"
}
# PNG width and height from the IHDR chunk.
png_size() {
	od -An -tu1 -j16 -N8 "$1" | awk '{ printf "%dx%d\n", $1*16777216+$2*65536+$3*256+$4, $5*16777216+$6*65536+$7*256+$8 }'
}
is_png() {
	[ "$(od -An -tx1 -N8 "$1" | tr -d ' \n')" = "89504e470d0a1a0a" ]
}

case $case_name in
view_snapshot)
	expect 0 "$station" view back --snapshot shot.png --size 400x480 --rotate 10,20,0 --edges
	is_png shot.png || fail "shot.png is not a PNG"
	[ "$(png_size shot.png)" = "400x480" ] || fail "size $(png_size shot.png)"
	ls shot.png.tmp.* 2>/dev/null && fail "temporary file left"
	expect 0 "$station" view back --snapshot asym.png --color asymmetry
	[ "$(png_size asym.png)" = "750x800" ] || fail "sized to the data: $(png_size asym.png)"
	cmp -s shot.png asym.png && fail "two views gave one picture"
	expect 4 "$station" view back --snapshot no/such/dir/x.png
	grep -q "no/such/dir/x.png" err.txt || fail "the output is not named"
	;;
view_bad_input)
	expect 3 "$station" view back --surface bad.surface --snapshot x.png
	grep -q "bad.surface:3001" err.txt || fail "no file:line in the message"
	[ -e x.png ] && fail "a snapshot was written from bad input"
	expect 3 "$station" view empty --surface back.surface --snapshot x.png
	grep -q "empty" err.txt || fail "the empty file is not named"
	expect 3 "$station" view missing --snapshot x.png
	grep -q "missing" err.txt || fail "the missing file is not named"
	expect 3 "$station" view lattice --snapshot x.png
	grep -q "lattice.surface" err.txt || fail "the missing surface is not named"
	expect 2 "$station" view back --size 10 --snapshot x.png
	expect 2 "$station" view back --color rainbow
	;;
view_no_display)
	expect 5 env -u DISPLAY -u WAYLAND_DISPLAY "$station" view back
	grep -q "no display" err.txt || fail "no reason given"
	# set but empty counts as none too, as for station model --view
	expect 5 env DISPLAY= WAYLAND_DISPLAY= "$station" view back
	grep -q "no display" err.txt || fail "empty DISPLAY taken for a display"
	expect 0 "$station" view --help
	;;
edit_script)
	cat > edit.txt <<'END'
# delete the lines 2-3-4-5, insert two (2-9, 9-5), delete a point
delete-line 2 5
insert-line 9 5
delete-point 14
END
	expect 0 "$station" edit-boundary lattice --script edit.txt
	printf '%s\n' 5 11 17 23 29 28 27 26 25 24 18 12 6 0 1 2 9 > want_bound
	printf '14\n' > want_del
	cmp -s lattice.final_bound want_bound || { cat lattice.final_bound; fail "final_bound"; }
	cmp -s lattice.delete_point want_del || fail "delete_point"
	# A second session starts from final_bound and delete_point.
	printf 'insert-point 14\ndelete-point 27\n' > edit2.txt
	expect 0 "$station" edit-boundary lattice --script edit2.txt
	grep -q "boundary lattice.final_bound (17 vertices), 1 deleted" err.txt || fail "did not start from final_bound"
	grep -q "replacing" err.txt || fail "replaced silently"
	printf '27\n' > want_del
	cmp -s lattice.delete_point want_del || fail "delete_point after the second session"
	grep -qx 27 lattice.final_bound && fail "27 still on the boundary"
	[ "$(wc -l < lattice.final_bound)" = 16 ] || fail "16 vertices expected"
	# Undo in a script.
	printf 'delete-point 7\nundo\n' | "$station" edit-boundary lattice --script - -n 2>err.txt || fail "undo script"
	;;
edit_refused)
	cp lattice.boundary before
	printf 'delete-line 2 5\ninsert-line 9 8 3\n' > bad.txt
	expect 3 "$station" edit-boundary lattice --script bad.txt
	grep -q "bad.txt:2: insert-line 3: line 8-3 would cross line 2-9" err.txt || fail "reason"
	[ -e lattice.final_bound ] && fail "written after a refusal"
	printf 'delete-line 2 5\n' > open.txt
	expect 1 "$station" edit-boundary lattice --script open.txt
	grep -q "open from 2 to 5" err.txt || fail "open gap not explained"
	[ -e lattice.final_bound ] && fail "an open boundary was saved"
	printf 'delete-line 9 5\n' > notb.txt
	expect 3 "$station" edit-boundary lattice --script notb.txt
	grep -q "not on the boundary" err.txt || fail "interior pick"
	printf 'frobnicate 1\n' > unk.txt
	expect 3 "$station" edit-boundary lattice --script unk.txt
	grep -q "unk.txt:1: unknown command" err.txt || fail "unknown command"
	;;
edit_bad_input)
	printf '0\n1\n99\n' > lattice.final_bound
	expect 3 "$station" edit-boundary lattice --script /dev/null
	grep -q "lattice.final_bound" err.txt || fail "bad boundary not named"
	# Self-crossing (29-6 crosses 13-0): loads, cannot be saved as it is.
	printf '0\n5\n29\n6\n13\n' > lattice.final_bound
	expect 1 "$station" edit-boundary lattice --script /dev/null
	grep -q "cannot save: line .* crosses line" err.txt || fail "crossing not explained"
	rm lattice.final_bound
	expect 3 "$station" edit-boundary empty --boundary lattice.boundary --script /dev/null
	grep -q "empty" err.txt || fail "empty model not named"
	expect 5 env -u DISPLAY -u WAYLAND_DISPLAY "$station" edit-boundary lattice
	grep -q "no display" err.txt || fail "no reason given"
	;;
edit_snapshot)
	printf 'delete-line 2 5\ninsert-line 9 5\ndelete-point 14\n' > e.txt
	expect 0 "$station" edit-boundary lattice --script e.txt --snapshot ed.png --size 640x560 -n
	[ "$(png_size ed.png)" = "640x560" ] || fail "size"
	[ -e lattice.final_bound ] && fail "dry run wrote"
	;;
preview)
	scan=$src/fixtures/scans/adolescent-normal
	[ -f "$scan/dots.png" ] || { echo "SKIP: no $scan"; exit 77; }
	expect 0 "$station" preview --replay "$scan" --snapshot pv.png --size 640x426
	[ "$(png_size pv.png)" = "640x426" ] || fail "size $(png_size pv.png)"
	grep -q "DOTS, MARKER OK (NO CALIBRATION)" err.txt || fail "status without calibration"
	"$station" calibrate station "$src/fixtures/calib/std" -o calib.yml >/dev/null 2>&1 || fail "calibrate"
	expect 0 "$station" preview --replay "$scan" --calib calib.yml --frames 2 --snapshot pv2.png
	grep -q "POINTS, MARKER OK - WELL PLACED" err.txt || fail "status with calibration"
	cmp -s pv.png pv2.png && fail "labels not shown"
	# the subject moved 120 mm to the right is not well placed
	if [ -f "$src/fixtures/scans/adolescent-shifted/dots.png" ]; then
		expect 0 "$station" preview --replay "$src/fixtures/scans/adolescent-shifted" \
			--calib calib.yml --snapshot pv3.png
		grep -q "SUBJECT RIGHT OF CENTRE BY 10 %" err.txt || fail "the shifted subject passed as well placed"
	fi
	expect 3 "$station" preview --replay "$dir/nonexistent" --snapshot x.png
	grep -q "nonexistent" err.txt || fail "missing scan not named"
	expect 3 "$station" preview --replay "$scan" --calib "$dir/none.yml" --snapshot x.png
	grep -q "none.yml" err.txt || fail "missing calibration not named"
	expect 5 env -u DISPLAY -u WAYLAND_DISPLAY "$station" preview --replay "$scan"
	expect 2 "$station" preview
	;;
*)
	fail "no case $case_name"
	;;
esac
echo "ok"
exit 0
