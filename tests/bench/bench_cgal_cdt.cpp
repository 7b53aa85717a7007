// CGAL peer for the constrained case: Constrained_Delaunay_triangulation_2
// (exact predicates, inexact constructions) of a station points file under a
// boundary polygon: range insertion of the points (CGAL's spatial sort), the
// polygon's segments as constraints, then the faces inside marked by a flood
// from the infinite face (the region McLain's constrained mode fills).
//   bench_cgal_cdt A BOUNDARY REPS  ->  "triangles_inside best_seconds"
// A: "x y z" a line; BOUNDARY: a point index a line.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Triangulation_vertex_base_with_info_2<unsigned, K> Vb;
typedef CGAL::Constrained_triangulation_face_base_2<K> Cfb;
typedef CGAL::Triangulation_face_base_with_info_2<int, K, Cfb> Fb;
typedef CGAL::Triangulation_data_structure_2<Vb, Fb> TDS;
typedef CGAL::Exact_predicates_tag Itag;
typedef CGAL::Constrained_Delaunay_triangulation_2<K, TDS, Itag> CDT;

int main(int argc, char **argv)
{
	if (argc != 4) {
		std::fprintf(stderr, "usage: %s A BOUNDARY REPS\n", argv[0]);
		return 2;
	}
	std::vector<std::pair<K::Point_2, unsigned>> pts;
	std::vector<unsigned> poly;
	double x, y, z;
	unsigned long ix;
	std::FILE *f = std::fopen(argv[1], "r");
	if (!f) {
		std::perror(argv[1]);
		return 1;
	}
	while (std::fscanf(f, "%lf %lf %lf", &x, &y, &z) == 3)
		pts.emplace_back(K::Point_2(x, y), (unsigned)pts.size());
	std::fclose(f);
	f = std::fopen(argv[2], "r");
	if (!f) {
		std::perror(argv[2]);
		return 1;
	}
	while (std::fscanf(f, "%lu", &ix) == 1) {
		if (ix >= pts.size()) {
			std::fprintf(stderr, "%s: index %lu out of range\n",
				     argv[2], ix);
			return 1;
		}
		poly.push_back((unsigned)ix);
	}
	std::fclose(f);
	int reps = std::atoi(argv[3]);
	double best = 1e30;
	std::size_t inside = 0;
	for (int r = 0; r < reps; r++) {
		auto t0 = std::chrono::steady_clock::now();
		CDT cdt;
		cdt.insert(pts.begin(), pts.end());
		std::vector<CDT::Vertex_handle> vh(pts.size());
		for (auto v = cdt.finite_vertices_begin();
		     v != cdt.finite_vertices_end(); ++v)
			vh[v->info()] = v;
		for (std::size_t i = 0; i < poly.size(); i++)
			cdt.insert_constraint(vh[poly[i]],
					      vh[poly[(i + 1) % poly.size()]]);
		// flood: 0 outside (reached from the infinite face without
		// crossing a constraint), 1 inside
		for (auto fc = cdt.all_faces_begin(); fc != cdt.all_faces_end(); ++fc)
			fc->info() = -1;
		std::vector<CDT::Face_handle> stack, next;
		stack.push_back(cdt.infinite_face());
		int level = 0;
		inside = 0;
		while (!stack.empty() && level < 2) {
			while (!stack.empty()) {
				CDT::Face_handle fh = stack.back();
				stack.pop_back();
				if (fh->info() != -1)
					continue;
				fh->info() = level;
				if (level == 1 && !cdt.is_infinite(fh))
					inside++;
				for (int e = 0; e < 3; e++) {
					CDT::Face_handle n = fh->neighbor(e);
					if (n->info() != -1)
						continue;
					if (cdt.is_constrained(CDT::Edge(fh, e)))
						next.push_back(n);
					else
						stack.push_back(n);
				}
			}
			stack.swap(next);
			next.clear();
			level++;
		}
		double s = std::chrono::duration<double>(
				   std::chrono::steady_clock::now() - t0)
				   .count();
		if (s < best)
			best = s;
	}
	std::printf("%zu %.6f\n", inside, best);
	return 0;
}
