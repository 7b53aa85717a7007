// delaunator peer (npm package, under node).
//   node bench_delaunator.js FILE REPS  ->  "triangles best_seconds"
'use strict';
const fs = require('fs');
// the package is an ES module; its UMD build, copied to a .cjs file by the
// script, loads with require()
const Delaunator = require(process.env.DELAUNATOR_CJS);
const buf = fs.readFileSync(process.argv[2]);
const n = Number(buf.readBigUInt64LE(0));
const coords = new Float64Array(2 * n);
for (let i = 0; i < 2 * n; i++) coords[i] = buf.readDoubleLE(8 + 8 * i);
const reps = parseInt(process.argv[3], 10);
let best = 1e30, tris = 0;
for (let r = 0; r < reps; r++) {
	const t0 = process.hrtime.bigint();
	const d = new Delaunator(coords);
	const s = Number(process.hrtime.bigint() - t0) * 1e-9;
	tris = d.triangles.length / 3;
	if (s < best) best = s;
}
console.log(`${tris} ${best.toFixed(6)}`);
