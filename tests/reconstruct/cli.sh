#!/usr/bin/env bash
# tests/reconstruct: `station reconstruct` on a fixture scan and on bad input.
#   cli.sh STATION SCAN_DIR CALIB.yml CASE
set -uo pipefail
station=$1 scan=$2 calib=$3 case=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }
# expect CODE MESSAGE-REGEX CMD...: exit code and a message on stderr
expect() {
	local code=$1 re=$2
	shift 2
	"$@" >"$tmp/out" 2>"$tmp/err"
	local rc=$?
	cat "$tmp/err"
	[ "$rc" -eq "$code" ] || fail "exit $rc, expected $code: $*"
	grep -Eq "$re" "$tmp/err" || fail "no message matching '$re'"
	[ ! -e "$tmp/A" ] || fail "A written on failure"
}

case $case in
ok)
	"$station" reconstruct --calib "$calib" --dots "$scan/dots.png" \
		--ambient "$scan/ambient.png" -o "$tmp/A" >"$tmp/out" || fail "exit $?"
	cat "$tmp/out"
	n=$(wc -l <"$tmp/A")
	[ "$n" -gt 1000 ] || fail "only $n points"
	[ "$(wc -l <"$tmp/A.labels")" -eq "$n" ] || fail "A.labels is not one line per point"
	[ "$(awk 'NR > 1' "$tmp/dots.tsv" | wc -l)" -ge "$n" ] || fail "dots.tsv shorter than A"
	head -1 "$tmp/dots.tsv" | grep -q '^u	v	area	peak	row	col$' || fail "dots.tsv header"
	# every point's label appears once in dots.tsv, and labelled rows there are points
	[ "$(awk 'NR > 1 && $5 >= 0' "$tmp/dots.tsv" | wc -l)" -eq "$n" ] || fail "labelled dots != points"
	awk 'NF != 3 { exit 1 }' "$tmp/A" || fail "A: not x y z per line"
	awk '$1 < 0 || $2 < 0 { exit 1 }' "$tmp/A.labels" || fail "A.labels: negative label"
	[ "$(sort "$tmp/A.labels" | uniq -d | wc -l)" -eq 0 ] || fail "a label used twice"
	grep -q "points" "$tmp/out" && grep -q "marker" "$tmp/out" || fail "no summary"
	ls "$tmp" | grep -q tmp && fail "temporary file left behind"
	exit 0 ;;
threads)
	# one thread and three give the same files, byte for byte; 0 and 9 are refused
	for n in 1 3; do
		mkdir -p "$tmp/t$n"
		"$station" reconstruct --calib "$calib" --dots "$scan/dots.png" \
			--ambient "$scan/ambient.png" --threads $n -q -o "$tmp/t$n/A" || fail "--threads $n: exit $?"
	done
	for f in A A.labels dots.tsv; do
		cmp "$tmp/t1/$f" "$tmp/t3/$f" || fail "$f differs between --threads 1 and 3"
	done
	expect 2 "threads '0'" "$station" reconstruct --calib "$calib" --dots "$scan/dots.png" \
		--threads 0 -o "$tmp/A"
	expect 2 "threads '9'" "$station" reconstruct --calib "$calib" --dots "$scan/dots.png" \
		--threads 9 -o "$tmp/A"
	exit 0 ;;
help)
	"$station" reconstruct --help | grep -q "Usage: station reconstruct" || fail "--help"
	"$station" reconstruct --help | grep -q -- "--threads N" || fail "--help: no --threads"
	expect 2 "required" "$station" reconstruct --dots "$scan/dots.png" -o "$tmp/A" ;;
no_dots)
	# the ambient frame as the dot frame: nothing to find
	expect 1 "no dots found" "$station" reconstruct --calib "$calib" \
		--dots "$scan/ambient.png" --ambient "$scan/ambient.png" -o "$tmp/A" ;;
corrupt_png)
	head -c 20000 "$scan/dots.png" >"$tmp/trunc.png"
	expect 3 "trunc.png" "$station" reconstruct --calib "$calib" \
		--dots "$tmp/trunc.png" -o "$tmp/A" ;;
missing_file)
	expect 3 "nothere.png" "$station" reconstruct --calib "$calib" \
		--dots "$tmp/nothere.png" -o "$tmp/A" ;;
wrong_size)
	sed -e 's/^image_width: .*/image_width: 1280/' "$calib" >"$tmp/small.yml"
	expect 3 "1920x1200|1280" "$station" reconstruct --calib "$tmp/small.yml" \
		--dots "$scan/dots.png" --ambient "$scan/ambient.png" -o "$tmp/A" ;;
calib_missing_key)
	awk 'BEGIN{skip=0} /^camera_matrix:/{skip=1} skip && /^[a-z_]+:/ && !/^camera_matrix:/{skip=0} !skip' \
		"$calib" >"$tmp/nokey.yml"
	expect 3 "camera_matrix" "$station" reconstruct --calib "$tmp/nokey.yml" \
		--dots "$scan/dots.png" -o "$tmp/A" ;;
camera_only)
	# a camera-only calibration (no projector model): nothing to triangulate with
	awk 'BEGIN{skip=0} /^[a-z_]+:/{skip=0} /^(projector|ray_table):/{skip=1} !skip' \
		"$calib" >"$tmp/cam.yml"
	expect 3 "projector" "$station" reconstruct --calib "$tmp/cam.yml" \
		--dots "$scan/dots.png" --ambient "$scan/ambient.png" -o "$tmp/A" ;;
ambient_mismatch)
	expect 3 "8-bit|16-bit|x" "$station" reconstruct --calib "$calib" \
		--dots "$scan/dots.png" --ambient "$SCAN16/ambient.png" -o "$tmp/A" ;;
*)
	fail "unknown case $case" ;;
esac
exit 0
