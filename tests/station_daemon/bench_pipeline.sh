#!/bin/sh
# The capture pipeline's stage times (medians, ms) on every fixture scan,
# in-process, with the exact calibration from the simulator's truth.
#   tests/station_daemon/bench_pipeline.sh BUILD_DIR [N]
# "frames to mesh" = reconstruction + boundary + McLain (SPEC 6: < 30 ms);
# the PNG encoding of both frames and the fsync'd visit write come after.
set -e
build=${1:?usage: $0 BUILD_DIR [N]}
n=${2:-5}
top=$(cd "$(dirname "$0")/../.." && pwd)
bin=$build/tests/station_daemon/test_station_daemon
echo "| scan | dots | points | tris | sequence | reconstruct | boundary | McLain | frames to mesh | PNG x2 | write |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for scan in "$top"/fixtures/scans/*/; do
	"$bin" bench_pipeline "${scan%/}" "$top/fixtures/calib/std/truth.json" "$n" ||
		echo "| $(basename "$scan") | failed |"
done
