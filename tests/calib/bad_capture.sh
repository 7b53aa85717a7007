#!/bin/sh
# `station calibrate station` on broken copies of a capture directory: each
# must fail with exit 3 (bad input) and a message naming the file and the
# reason, never crash. Usage: bad_capture.sh STATION FIXTURE_DIR WORK_DIR OTHER_IMAGE
station=$1 src=$2 work=$3 other=$4
[ -f "$src/capture.json" ] || exit 77
rm -rf "$work" && mkdir -p "$work" || exit 1
fail=0

expect() { # name, expected exit code, expected text in stderr, dir
	"$station" calibrate station "$4" -o "$work/out.yml" >/dev/null 2>"$work/err.txt"
	rc=$?
	if [ "$rc" -ne "$2" ] || ! grep -q -- "$3" "$work/err.txt"; then
		echo "FAIL $1: exit $rc (want $2), stderr:"; cat "$work/err.txt"; fail=1
	else
		echo "ok   $1: $(tail -n 1 "$work/err.txt")"
	fi
	[ ! -e "$work/out.yml" ] || { echo "FAIL $1: output written"; fail=1; }
}

mk() { rm -rf "$work/$1"; mkdir -p "$work/$1"; cp "$src"/capture.json "$src"/pose*_board.png "$src"/pose*_dots.png "$work/$1/"; }

mk corrupt
head -c 3000 "$src/pose03_board.png" > "$work/corrupt/pose03_board.png"
expect corrupt_png 3 "pose03_board.png.*decode" "$work/corrupt"

mk size
cp "$other" "$work/size/pose02_dots.png"
expect wrong_size 3 "pose02.*640x480" "$work/size"

mk missing_file
rm "$work/missing_file/pose05_dots.png"
expect missing_image 3 "pose05_dots.png: No such file" "$work/missing_file"

mk json
sed 's/"inner_rows"/"rows_inner"/' "$src/capture.json" > "$work/json/capture.json"
expect missing_key 3 "capture.json: board.inner_rows: missing" "$work/json"

mk badjson
head -c 200 "$src/capture.json" > "$work/badjson/capture.json"
expect truncated_json 3 "capture.json:.*not valid JSON" "$work/badjson"

mk cams
cp "$src"/cam*_board.png "$work/cams/"
rm "$work/cams/cam03_board.png"
expect missing_camera_view 3 "cam03_board.png: No such file" "$work/cams"

mk camtype
sed 's/"camera_poses":/"camera_poses": 3, "x":/' "$src/capture.json" > "$work/camtype/capture.json"
expect camera_poses_type 3 "capture.json: camera_poses: not an array" "$work/camtype"

# the camera views' own board (camera_board): malformed -> exit 3 naming the file
mk camboard_type
sed 's/"camera_board":[[:space:]]*{/"camera_board": 5, "x": {/' "$src/capture.json" > "$work/camboard_type/capture.json"
expect camera_board_type 3 "capture.json: camera_board: not an object" "$work/camboard_type"

mk camboard_key
sed '/"camera_board"/,/}/ s/"inner_cols"/"cols_inner"/' "$src/capture.json" > "$work/camboard_key/capture.json"
expect camera_board_missing_key 3 "capture.json: camera_board.inner_cols: missing" "$work/camboard_key"

mk camboard_square
sed '/"camera_board"/,/}/ s/"square_mm":[[:space:]]*[0-9.]*/"square_mm": -40/' "$src/capture.json" > "$work/camboard_square/capture.json"
expect camera_board_square 3 "capture.json: camera_board: square_mm must be > 0" "$work/camboard_square"

mk camboard_kind
sed '/"camera_board"/,/}/ s/"chessboard"/"charuco"/' "$src/capture.json" > "$work/camboard_kind/capture.json"
expect camera_board_kind 3 "capture.json: camera_board.type: only" "$work/camboard_kind"

expect no_dir 3 "capture.json: No such file" "$work/nonexistent"
exit $fail
