// CGAL peer: Delaunay_triangulation_2 (exact predicates, inexact
// constructions), range insertion (CGAL's spatial sort).
//   bench_cgal FILE REPS  ->  "triangles best_seconds"
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Delaunay_triangulation_2<K> DT;

int main(int argc, char **argv)
{
	if (argc != 3) {
		std::fprintf(stderr, "usage: %s FILE REPS\n", argv[0]);
		return 2;
	}
	std::FILE *f = std::fopen(argv[1], "rb");
	std::uint64_t n = 0;
	if (!f || std::fread(&n, 8, 1, f) != 1)
		return 1;
	std::vector<double> xy(2 * n);
	if (std::fread(xy.data(), sizeof(double), 2 * n, f) != 2 * n)
		return 1;
	std::fclose(f);
	int reps = std::atoi(argv[2]);
	double best = 1e30;
	std::size_t tris = 0;
	for (int r = 0; r < reps; r++) {
		auto t0 = std::chrono::steady_clock::now();
		std::vector<K::Point_2> pts;
		pts.reserve(n);
		for (std::uint64_t i = 0; i < n; i++)
			pts.emplace_back(xy[2 * i], xy[2 * i + 1]);
		DT dt(pts.begin(), pts.end());
		double s = std::chrono::duration<double>(
				   std::chrono::steady_clock::now() - t0)
				   .count();
		tris = dt.number_of_faces();
		if (s < best)
			best = s;
	}
	std::printf("%zu %.6f\n", tris, best);
	return 0;
}
