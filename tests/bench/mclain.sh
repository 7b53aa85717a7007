#!/bin/sh
# McLain benchmark: our triangulation against CGAL's Delaunay_triangulation_2,
# Qhull (qdelaunay via libqhull_r) and delaunator (npm, under node), on the
# same inputs in the same run. Not a test: it prints a table.
#
#   tests/bench/mclain.sh [--quick]
#
# Installs the peers if missing (apt-get install -y libcgal-dev libqhull-dev
# nodejs npm; npm install delaunator into a temporary directory), builds the
# drivers in tests/bench/ with -O2, then for each input (uniform and
# jittered lattice, n = 2k, 20k, 200k, 1M, plus the 2,000-point back):
#   tri ms    best of REPS triangulations inside the process (25 at 2k,
#             8 at 20k, 3 at 200k, 2 at 1M)
#   proc ms   the whole process (start, read the input, one triangulation,
#             exit), measured outside
#   ns/pt     tri time per point
# and checks that every peer reports the same triangle count. The
# constrained rows (back-lab, back-th): fixtures/points/back_2000/A
# under its boundary from the labels and from the thesis method, McLain's
# constrained mode against CGAL's Constrained_Delaunay_triangulation_2.
# --quick: n = 2k and 20k only. ROUNDS=N (default 2): every peer runs in
# each of N rounds (the peers in turn), the best round is printed.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/mclain-bench.XXXXXX")
trap 'rm -rf "$work"' EXIT INT TERM

sizes="2000 20000 200000 1000000"
[ "${1:-}" = "--quick" ] && sizes="2000 20000"
rounds=${ROUNDS:-2}

# ---- peers
missing=""
[ -f /usr/include/CGAL/Delaunay_triangulation_2.h ] || missing="$missing libcgal-dev"
[ -f /usr/include/libqhull_r/libqhull_r.h ] || missing="$missing libqhull-dev"
command -v node >/dev/null 2>&1 || missing="$missing nodejs"
command -v npm >/dev/null 2>&1 || missing="$missing npm"
if [ -n "$missing" ]; then
	echo "installing:$missing" >&2
	if [ "$(id -u)" -eq 0 ]; then
		apt-get install -y $missing >&2
	else
		sudo apt-get install -y $missing >&2
	fi
fi
echo "npm install delaunator (in $work)" >&2
(cd "$work" && npm install --silent --no-audit --no-fund delaunator >&2)
# the package is an ES module: its UMD build, as .cjs, loads with require()
cp "$work/node_modules/delaunator/delaunator.js" "$work/delaunator.cjs"
dl_ver=$(node -e "console.log(require('$work/node_modules/delaunator/package.json').version)")

# ---- build
cc=${CC:-cc}
cxx=${CXX:-c++}
$cc -std=c11 -O2 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -I"$root" \
	-I"$here" "$here/bench_mclain.c" "$root/surface/predicates.c" \
	"$root/surface/mclain.c" "$root/surface/dups.c" \
	"$root/surface/errors.c" "$root/surface/boundary.c" -lm -o "$work/mclain"
$cxx -std=c++17 -O2 -DNDEBUG "$here/bench_cgal.cpp" -o "$work/cgal" -lgmp -lmpfr
$cxx -std=c++17 -O2 -DNDEBUG "$here/bench_cgal_cdt.cpp" -o "$work/cgal_cdt" -lgmp -lmpfr
$cc -std=c11 -O2 -D_POSIX_C_SOURCE=200809L "$here/bench_qhull.c" \
	-o "$work/qhull" -lqhull_r -lm

# ---- run
ms() { awk -v s="$1" 'BEGIN { printf "%.3f", s * 1000 }'; }
now_ns() { date +%s%N; }

peers="mclain cgal qhull delaunator"
runp() { # peer file reps
	case $1 in
	delaunator) DELAUNATOR_CJS="$work/delaunator.cjs" node "$here/bench_delaunator.js" "$2" "$3" ;;
	*) "$work/$1" "$2" "$3" ;;
	esac
}

echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $(uname -m); best of $rounds rounds"
echo "peers: CGAL $(dpkg-query -W -f '${Version}' libcgal-dev 2>/dev/null || echo ?)," \
	"Qhull $(dpkg-query -W -f '${Version}' libqhull-dev 2>/dev/null || echo ?)," \
	"delaunator $dl_ver (node $(node --version))"
printf '%-8s %8s  %-10s %9s %10s %10s %8s  %s\n' input n peer triangles \
	"tri ms" "proc ms" "ns/pt" "vs fastest peer"

bench_one() { # kind n
	kind=$1
	n=$2
	f="$work/$kind-$n.bin"
	"$work/mclain" gen "$kind" "$n" "$f"
	# more runs where one is short: a burst of load from elsewhere then
	# rarely covers all of them
	reps=25
	[ "$n" -ge 20000 ] && reps=8
	[ "$n" -ge 200000 ] && reps=3
	[ "$n" -ge 1000000 ] && reps=2
	counts=""
	best_peer=""
	res=""
	# ROUNDS rounds, the peers in turn within each (a burst of load from
	# elsewhere then hits every peer alike); each figure is the best round
	for p in $peers; do rm -f "$work/best.$p"; done
	r=0
	while [ "$r" -lt "$rounds" ]; do
		r=$((r + 1))
		for p in $peers; do
			out=$(runp "$p" "$f" "$reps")
			t0=$(now_ns)
			runp "$p" "$f" 1 >/dev/null
			t1=$(now_ns)
			tris=${out% *}
			sec=${out#* }
			proc=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", (b - a) / 1e6 }')
			if [ -f "$work/best.$p" ]; then
				read -r otris osec oproc <"$work/best.$p"
				[ "$otris" = "$tris" ] || tris="$otris/$tris"
				sec=$(awk -v a="$sec" -v b="$osec" 'BEGIN { printf "%.6f", (a < b ? a : b) }')
				proc=$(awk -v a="$proc" -v b="$oproc" 'BEGIN { printf "%.3f", (a < b ? a : b) }')
			fi
			echo "$tris $sec $proc" >"$work/best.$p"
		done
	done
	for p in $peers; do
		read -r tris sec proc <"$work/best.$p"
		res="$res$p $tris $sec $proc
"
		counts="$counts $tris"
		if [ "$p" != mclain ]; then
			if [ -z "$best_peer" ] || awk -v a="$sec" -v b="$best_peer" 'BEGIN { exit !(a < b) }'; then
				best_peer=$sec
			fi
		fi
	done
	echo "$res" | while read -r p tris sec proc; do
		[ -n "$p" ] || continue
		ratio=$(awk -v a="$sec" -v b="$best_peer" 'BEGIN { printf "%.2f", a / b }')
		nspt=$(awk -v a="$sec" -v n="$n" 'BEGIN { printf "%.0f", a * 1e9 / n }')
		printf '%-8s %8s  %-10s %9s %10s %10s %8s  %s\n' "$kind" "$n" "$p" \
			"$tris" "$(ms "$sec")" "$proc" "$nspt" "$ratio"
	done
	first=$(echo $counts | cut -d' ' -f1)
	for c in $counts; do
		if [ "$c" != "$first" ]; then
			echo "  COUNT MISMATCH on $kind $n:$counts" >&2
			mismatch=1
		fi
	done
}

# The committed back (fixtures/points/back_2000/A) under its boundary from
# the labels and from the thesis grid method: McLain's constrained mode
# against CGAL's Constrained_Delaunay_triangulation_2 with the same polygon
# (points, constraints, the inside marked); the unconstrained McLain time
# on the same points beside it.
bench_poly() { # how tag
	how=$1
	tag=$2
	A="$root/fixtures/points/back_2000/A"
	b="$work/A.$how"
	"$work/mclain" boundary "$A" "$how" "$b"
	n=$(wc -l <"$A")
	mc=1
	mu=1
	cc_=1
	r=0
	while [ "$r" -lt "$rounds" ]; do
		r=$((r + 1))
		set -- $("$work/mclain" polygon "$A" "$b" 20)
		mt=$1
		mc=$(awk -v a="$2" -v b="$mc" 'BEGIN { print (a < b ? a : b) }')
		mu=$(awk -v a="$4" -v b="$mu" 'BEGIN { print (a < b ? a : b) }')
		set -- $("$work/cgal_cdt" "$A" "$b" 20)
		ct=$1
		cc_=$(awk -v a="$2" -v b="$cc_" 'BEGIN { print (a < b ? a : b) }')
	done
	printf '%-8s %8s  %-10s %9s %10s %10s %8s  %s\n' "$tag" "$n" \
		mclain-c "$mt" "$(ms "$mc")" - \
		"$(awk -v a="$mc" -v n="$n" 'BEGIN { printf "%.0f", a * 1e9 / n }')" \
		"$(awk -v a="$mc" -v b="$cc_" 'BEGIN { printf "%.2f", a / b }') (unconstrained $(ms "$mu") ms)"
	printf '%-8s %8s  %-10s %9s %10s %10s %8s  %s\n' "$tag" "$n" \
		cgal-cdt "$ct" "$(ms "$cc_")" - \
		"$(awk -v a="$cc_" -v n="$n" 'BEGIN { printf "%.0f", a * 1e9 / n }')" 1.00
	if [ "$mt" != "$ct" ]; then
		echo "  COUNT MISMATCH on $tag: $mt $ct" >&2
		mismatch=1
	fi
}

mismatch=0
bench_one back 2000
out=$("$work/mclain" constrained 20)
printf '%-8s %8s  %-10s %9s %10s %10s %8s  %s\n' back-c 2000 mclain \
	"${out% *}" "$(ms "${out#* }")" - - "(constrained by its outline; no peer)"
bench_poly labels back-lab
bench_poly thesis back-th
for kind in uniform lattice; do
	for n in $sizes; do
		bench_one "$kind" "$n"
	done
done
[ "$mismatch" = 0 ] && echo "triangle counts: equal across peers" ||
	echo "triangle counts: MISMATCH (see above)"
