#!/bin/sh
# regen_check.sh SIM SOURCE_DIR WORK_DIR WHICH: regenerates one committed
# fixture (a scan, or pose 1 and camera view 1 of calib/std) and compares it
# byte for byte.
set -eu
sim=$1 src=$2 work=$3 which=$4
mkdir -p "$work"
if [ "$which" = calib/std ]; then
	rm -rf "$work/calib/std"
	sh "$src/fixtures/regenerate.sh" --sim "$sim" --out "$work" --only calib/std --pose 1 2>/dev/null
	sh "$src/fixtures/regenerate.sh" --sim "$sim" --out "$work" --only calib/std --camera-view 1 2>/dev/null
	files="pose01_board.png pose01_dots.png truth_pose01.tsv cam01_board.png"
	dir=calib/std
else
	rm -rf "$work/scans/$which"
	sh "$src/fixtures/regenerate.sh" --sim "$sim" --out "$work" --only "$which" 2>/dev/null
	files="ambient.png dots.png meta.json truth.tsv"
	dir=scans/$which
fi
status=0
for f in $files; do
	if ! cmp "$work/$dir/$f" "$src/fixtures/$dir/$f"; then
		echo "regen_check: $dir/$f differs from the committed file" >&2
		status=1
	fi
done
[ $status = 0 ] && echo "regen_check: $dir: $files identical"
exit $status
