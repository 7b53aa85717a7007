#!/usr/bin/env bash
# Detection benchmark (not a CTest test): our dot detector against OpenCV's
# SimpleBlobDetector on the same 1920x1200 fixture frame in the same run
# (CPU time, dots found, false dots, centroid RMS against the simulator's
# truth), then frames-to-points time of the whole reconstruction.
#
#   tests/bench/detect.sh [SCAN_DIR] [CALIB.yml]
#
# SCAN_DIR defaults to fixtures/scans/adolescent-normal; CALIB.yml defaults
# to the calibration estimated from fixtures/calib/std by
# `station calibrate station` (run here if the build has no copy).
# BUILD_DIR (default build/bench) is configured and built as needed.
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
build=${BUILD_DIR:-$top/build/bench}
scan=${1:-$top/fixtures/scans/adolescent-normal}
calib=${2:-}

if [ ! -f "$build/CMakeCache.txt" ]; then
	cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build "$build" -j2 --target detect_bench station >/dev/null
if [ -z "$calib" ]; then
	calib=$build/bench-calib.yml
	if [ ! -f "$calib" ]; then
		echo "calibrating from fixtures/calib/std ..." >&2
		"$build/station/station" calibrate station "$top/fixtures/calib/std" -o "$calib" >/dev/null
	fi
fi

echo "# $(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
"$build/tests/reconstruct/detect_bench" --dots "$scan/dots.png" --ambient "$scan/ambient.png" \
	--truth "$scan/truth.tsv" --calib "$calib" --reps "${REPS:-15}"
