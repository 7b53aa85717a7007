#!/usr/bin/env bash
# station.cli.* cases, end to end on a copy of the committed back.
# Usage: cli_test.sh CASE STATION CHECK_MODEL FIXTURE_DIR WORK_DIR
set -u
case_name=$1 station=$(realpath "$2") check=$(realpath "$3") fixture=$(cd "$4" && pwd) work=$5/$1
rm -rf "$work" && mkdir -p "$work" && cp "$fixture/A" "$fixture/A.labels" "$work/" || exit 1
cd "$work" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
run() { # expected-exit command...
	local want=$1; shift
	"$@" >out.txt 2>err.txt
	local got=$?
	cat out.txt err.txt
	[ "$got" = "$want" ] || fail "$* exited $got, expected $want"
}

case $case_name in
model)
	run 0 "$station" model A
	for f in A.boundary A.surface A.ply; do [ -s $f ] || fail "$f missing"; done
	grep -q "McLain under the boundary" out.txt || fail "no McLain line"
	grep -Eq "in [0-9.]+ ms" out.txt || fail "no timing"
	"$check" A A.surface A.boundary A.ply || fail "model invalid"
	;;
model_skip)
	run 0 "$station" model A
	sum1=$(cat A.boundary A.surface A.ply | md5sum)
	run 0 "$station" model A
	for s in boundary triangulate export; do
		grep -q "^$s: skipped" out.txt || fail "$s not skipped"
	done
	[ "$sum1" = "$(cat A.boundary A.surface A.ply | md5sum)" ] || fail "outputs changed"
	run 0 "$station" model A --force
	grep -q skipped out.txt && fail "--force skipped a stage"
	"$check" A A.surface A.boundary A.ply || fail "forced model invalid"
	;;
model_new_version)
	run 0 "$station" model A
	run 0 "$station" model A --new-version
	[ -s A.surface.2 ] && [ -s A.ply.2 ] || fail "no .2 versions"
	"$check" A A.surface.2 A.boundary A.ply.2 || fail "version 2 invalid"
	run 0 "$station" model A --new-version --grid 30x36 --thesis
	[ -s A.boundary.2 ] && [ -s A.surface.3 ] && [ -s A.ply.3 ] || fail "no .3 versions"
	"$check" A A.surface.3 A.boundary.2 A.ply.3 || fail "version 3 invalid"
	;;
model_final_bound)
	# the technician's edited boundary and deletions are honoured
	run 0 "$station" boundary A --thesis -o A.final_bound
	run 0 "$station" model A
	grep -q "using the technician's A.final_bound" out.txt || fail "final_bound not used"
	"$check" A A.surface A.final_bound A.ply || fail "model invalid"
	;;
model_edit)
	# the package with the technician's correction in between (an edit
	# script: no display needed): a boundary vertex deleted, the surface
	# made anew under A.final_bound, without it
	run 0 "$station" model A
	v=$(sed -n 5p A.boundary)
	printf 'delete-point %s\n' "$v" > edits.txt
	run 0 "$station" model A --edit-script edits.txt
	[ -s A.final_bound ] && [ -s A.delete_point ] || fail "edits not saved"
	[ "$(cat A.delete_point)" = "$v" ] || fail "A.delete_point is not $v"
	grep -qx "$v" A.final_bound && fail "deleted vertex $v still on A.final_bound"
	[ -s A.surface.2 ] && [ -s A.ply.2 ] || fail "no new version after the edit"
	awk -v d="$v" '$1 == d || $2 == d || $3 == d { found = 1 } END { exit !found }' A.surface.2 &&
		fail "deleted point $v is in a triangle"
	"$check" A A.surface.2 A.final_bound A.ply.2 || fail "edited model invalid"
	# a refused edit stops the package before triangulation
	echo "delete-line 0 0" > bad.txt
	run 3 "$station" model A --edit-script bad.txt
	[ -e A.surface.3 ] && fail "triangulated after a refused edit"
	# --edit without a display is refused up front
	DISPLAY= WAYLAND_DISPLAY= run 5 "$station" model A --edit
	grep -q "needs a display" err.txt || fail "no display message"
	;;
deleted)
	# a point the technician deleted takes no part
	d=$(awk '$1 == 20 && $2 == 24 { print NR - 1 }' A.labels)
	[ -n "$d" ] || fail "no dot (20, 24) in the fixture"
	echo "$d" > A.delete_point
	run 0 "$station" model A
	grep -q "1 deleted" out.txt || fail "deletion not reported"
	awk -v d="$d" '$1 == d || $2 == d || $3 == d { found = 1 } END { exit !found }' A.surface &&
		fail "deleted point $d is in a triangle"
	"$check" A A.surface A.boundary A.ply || fail "model invalid"
	;;
thesis)
	run 0 "$station" boundary A --thesis
	grep -q "thesis 3.5.3 method, grid 34x39" out.txt || fail "default grid not 34x39 for 1,896 points"
	run 0 "$station" triangulate A
	"$check" A A.surface A.boundary || fail "thesis model invalid"
	run 0 "$station" quality A
	grep -q "smallest/largest angle, x-y plane: 0.4" out.txt || fail "quality"
	;;
exists)
	run 0 "$station" boundary A
	run 4 "$station" boundary A
	grep -q "exists; --force" err.txt || fail "no reason given"
	run 0 "$station" boundary A --new-version
	[ -s A.boundary.2 ] || fail "no A.boundary.2"
	run 0 "$station" boundary A --force
	run 4 "$station" boundary A -o no-such-dir/A.boundary
	grep -q "no-such-dir/A.boundary: cannot create temporary file" err.txt || fail "unwritable output"
	ls no-such-dir 2>/dev/null && fail "something was written"
	# two points with one label: the thesis method takes over, saying so
	sed -i '2s/.*/0 0/;3s/.*/0 0/' A.labels
	run 0 "$station" boundary A --force
	grep -q "A.labels: no boundary from the labels (two points carry the same label); using the thesis method" err.txt ||
		fail "no fallback message"
	run 1 "$station" boundary A --force --from-labels
	;;
bad_points)
	sed -i '5s/.*/1.0 nan 3.0/' A
	run 3 "$station" model A
	grep -q "A:5: y: not a finite number" err.txt || fail "no file:line"
	[ -e A.boundary ] && fail "output written from bad input"
	cp "$fixture/A" A
	sed -i '7s/$/ 4/' A
	run 3 "$station" boundary A
	grep -q "A:7: more than 3 values" err.txt || fail "no file:line"
	: > A
	run 3 "$station" boundary A
	grep -q "A:1: empty file" err.txt || fail "empty file"
	;;
bad_boundary)
	printf '0\n1\n2\n3\n' > A.boundary.bad
	python3 - <<'PY' || exit 1
pts = [tuple(map(float, l.split())) for l in open("A")]
# a bow tie over the four extreme points: crossing segments
i = sorted(range(len(pts)), key=lambda k: pts[k][0] + pts[k][1])
j = sorted(range(len(pts)), key=lambda k: pts[k][0] - pts[k][1])
ll, ur, lr, ul = i[0], i[-1], j[-1], j[0]
open("A.boundary.bad", "w").write("%d\n%d\n%d\n%d\n" % (ll, ur, lr, ul))
PY
	run 3 "$station" triangulate A --boundary A.boundary.bad
	grep -q "A.boundary.bad:3: segment .* (lines 1-2) crosses segment .* (lines 3-4)" err.txt || fail "crossing not named"
	printf '0\n1\n5000\n' > A.boundary.bad
	run 3 "$station" triangulate A --boundary A.boundary.bad
	grep -q "A.boundary.bad:3: index 5000 out of range" err.txt || fail "range"
	printf '0\n1\n0\n' > A.delete_point
	run 3 "$station" triangulate A --unconstrained
	grep -q "A.delete_point:3: index 0 repeated" err.txt || fail "duplicate"
	;;
export)
	run 0 "$station" model A
	run 0 "$station" export A --format obj
	run 0 "$station" export A --format stl
	run 0 "$station" export A --format ply --ascii -o A.ascii.ply
	[ "$(grep -c '^f ' A.obj)" = "$(wc -l < A.surface)" ] || fail "OBJ faces"
	[ "$(stat -c %s A.stl)" = "$((84 + 50 * $(wc -l < A.surface)))" ] || fail "STL size"
	head -2 A.ascii.ply | grep -q "format ascii 1.0" || fail "ASCII PLY"
	run 2 "$station" export A --format xyz
	run 2 "$station" export A
	run 0 "$station" quality A --json
	grep -Eq '"angle_ratio_3d": 0\.[0-9]+,' out.txt || fail "json"
	;;
help)
	for c in boundary triangulate quality export model; do
		run 0 "$station" $c --help
		grep -q "^Usage: station $c" out.txt || fail "$c --help"
		run 2 "$station" $c
		run 2 "$station" $c --no-such-option A
	done
	run 2 "$station" boundary A --grid 1x5
	run 3 "$station" triangulate A
	grep -q "neither A.final_bound nor A.boundary" err.txt || fail "missing boundary message"
	run 3 "$station" quality nothing-here
	;;
*)
	fail "unknown case $case_name"
	;;
esac
echo "ok: $case_name"
