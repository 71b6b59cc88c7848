// slict_bench_map_query: the map server's queries in process, on a map file (map.slictmap, as the export_map
// service writes it), with the latency distribution of each (BENCHMARK.md "Map queries"):
//   box_fixed                            the box given with --box (octree), as slict_map_client repeats it
//   box_octree / box_linear / box_cgal   surfels whose mean lies in a random box (every depth): the octree's own
//                                        traversal (what the server answers with), a linear scan over every node,
//                                        and CGAL's Kd-tree (Fuzzy_iso_box) over the means, built beforehand
//   sphere_octree / sphere_cgal          the same for balls (Fuzzy_sphere)
//   cgal_build                           collecting every surfel and building the Kd-tree (what a server must
//                                        redo after each map change to answer from a current tree)
//   associate_1000 / associate_10000     associate_points() of points near the map's surfaces
//   insert_keyframe                      re-inserting the file's keyframes in order into a fresh map: how long
//                                        the server's executor is busy with one keyframe (a query waits at most
//                                        that long)
//   export_surfels / export_mesh         the surfel PLY export and the surface mesh (reconstruction + PLY)
// and writes the association point sets as text files (x y z per line) for slict_map_client --points, so the
// same queries can be timed over DDS. Box and sphere centres are random map surfel means; boxes have edge
// --box-edge, balls radius --box-edge / 2.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "slict/mapping/map_export.hpp"
#include "slict/mapping/map_file.hpp"
#include "slict/mapping/map_query.hpp"
#include "slict/mapping/mesh_ply.hpp"
#include "slict/mapping/surfel_index.hpp"

namespace {

using namespace slict;
using namespace slict::mapping;
using Clock = std::chrono::steady_clock;

struct Stats {
  std::string name;
  std::vector<double> ms;
  double extra = 0;  // mean answer size
};

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::min<double>(static_cast<double>(v.size()) - 1, std::ceil(q * static_cast<double>(v.size())) - 1))];
}

template <class F>
Stats time_it(const std::string& name, int runs, F&& f) {
  Stats s{name, {}, 0};
  double answers = 0;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = Clock::now();
    answers += static_cast<double>(f(i));
    s.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  s.extra = answers / runs;
  return s;
}

void print(const Stats& s) {
  std::printf("%-16s %6zu runs  p50 %9.3f ms  p99 %9.3f ms  max %9.3f ms  mean answer %.0f\n", s.name.c_str(), s.ms.size(),
              quantile(s.ms, 0.5), quantile(s.ms, 0.99), *std::max_element(s.ms.begin(), s.ms.end()), s.extra);
}

std::vector<Eigen::Vector3d> near_surfaces(const std::vector<QueriedSurfel>& surfels, size_t n, std::mt19937& rng) {
  std::uniform_int_distribution<size_t> pick(0, surfels.size() - 1);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < n; ++i) {
    const Surfel& s = surfels[pick(rng)].surfel;
    out.push_back(s.mean + Eigen::Vector3d(u(rng), u(rng), u(rng)));
  }
  return out;
}

void write_points(const std::vector<Eigen::Vector3d>& p, const std::string& path) {
  std::ofstream out(path);
  out.precision(9);
  for (const auto& q : p) out << q.x() << " " << q.y() << " " << q.z() << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"slict_bench_map_query: the map server's queries in process, with their latency distribution"};
  std::string map_path, points_dir, export_dir;
  double edge = 20;
  int runs = 200;
  app.add_option("--map", map_path, "map.slictmap (export_map's native format)")->required()->check(CLI::ExistingFile);
  app.add_option("--box-edge", edge, "m: box edge (ball diameter)")->check(CLI::PositiveNumber);
  app.add_option("--runs", runs, "calls per query kind")->check(CLI::Range(1, 100000));
  app.add_option("--write-points", points_dir, "write points_1000.txt and points_10000.txt into DIR");
  app.add_option("--export-dir", export_dir, "folder for the export timings (default: beside the map)");
  std::vector<double> fixed_box;
  app.add_option("--box", fixed_box, "also time this box (xmin ymin zmin xmax ymax zmax), the query slict_map_client repeats")
      ->expected(6);
  bool queries_only = false;
  app.add_flag("--queries-only", queries_only, "skip the insertion and export timings");
  bool keep_all = false;
  app.add_flag("--keep-all", keep_all, "associate keeping every passing surfel (default: finest, as config/sim.yaml)");
  CLI11_PARSE(app, argc, argv);

  AssociationOptions association;
  association.keep = keep_all ? AssociationKeep::kAll : AssociationKeep::kFinest;
  auto loaded = load_map(map_path, association);
  if (!loaded.ok()) {
    std::fprintf(stderr, "slict_bench_map_query: %s\n", loaded.error().message.c_str());
    return 2;
  }
  // The file keeps the octree's shape; the association options are config/sim.yaml's (the defaults with
  // keep: finest) unless --keep-all, the server limits the defaults.
  const SurfelMap& map = *loaded;
  const MapStats ms = map.stats();
  const std::vector<QueriedSurfel> all = collect_surfels(map);
  std::printf("map %s: %zu keyframes, %llu points, %zu nodes\n", map_path.c_str(), ms.keyframes,
              static_cast<unsigned long long>(ms.points), all.size());
  std::mt19937 rng(1);
  std::uniform_int_distribution<size_t> pick(0, all.size() - 1);
  std::vector<SurfelQuery> boxes, spheres;
  for (int i = 0; i < runs; ++i) {
    const Eigen::Vector3d c = all[pick(rng)].surfel.mean;
    SurfelQuery b;
    b.region = QueryRegion::box(c.array() - edge / 2, c.array() + edge / 2);
    boxes.push_back(b);
    SurfelQuery s;
    s.region = QueryRegion::sphere(c, edge / 2);
    spheres.push_back(s);
  }
  std::vector<Stats> out;
  out.push_back(time_it("box_octree", runs, [&](int i) { return query_surfels(map, boxes[size_t(i)])->size(); }));
  if (!fixed_box.empty()) {
    SurfelQuery f;
    f.region = QueryRegion::box({fixed_box[0], fixed_box[1], fixed_box[2]}, {fixed_box[3], fixed_box[4], fixed_box[5]});
    out.push_back(time_it("box_fixed", runs, [&](int) { return query_surfels(map, f)->size(); }));
  }
  out.push_back(time_it("box_linear", std::min(runs, 50), [&](int i) { return query_surfels_exhaustive(map, boxes[size_t(i)]).size(); }));
  std::optional<SurfelIndex> index;
  out.push_back(time_it("cgal_build", 5, [&](int) {
    index.emplace(collect_surfels(map));
    return index->size();
  }));
  out.push_back(time_it("box_cgal", runs, [&](int i) { return index->query(boxes[size_t(i)]).size(); }));
  out.push_back(time_it("sphere_octree", runs, [&](int i) { return query_surfels(map, spheres[size_t(i)])->size(); }));
  out.push_back(time_it("sphere_cgal", runs, [&](int i) { return index->query(spheres[size_t(i)]).size(); }));
  for (size_t n : {size_t{1000}, size_t{10000}}) {
    std::vector<std::vector<Eigen::Vector3d>> sets;
    for (int i = 0; i < 20; ++i) sets.push_back(near_surfaces(all, n, rng));
    if (!points_dir.empty()) write_points(sets[0], points_dir + "/points_" + std::to_string(n) + ".txt");
    out.push_back(time_it("associate_" + std::to_string(n), std::min(runs, 100), [&](int i) {
      auto a = associate_points(map, sets[size_t(i) % sets.size()], {});
      size_t matched = 0;
      for (const PointAssociation& p : *a) matched += p.matches > 0;
      return matched;
    }));
  }
  if (queries_only) {
    for (const Stats& st : out) print(st);
    return 0;
  }
  {
    auto fresh = SurfelMap::create(map.options());
    const std::vector<uint64_t> ids = map.keyframe_ids();
    out.push_back(time_it("insert_keyframe", static_cast<int>(ids.size()), [&](int i) {
      const Keyframe& kf = *map.find_keyframe(ids[size_t(i)]);
      (void)fresh->insert_keyframe(kf);
      return kf.cloud_body->size();
    }));
  }
  const std::string dir = export_dir.empty() ? std::filesystem::path(map_path).parent_path().string() + "/bench_exports" : export_dir;
  std::filesystem::create_directories(dir);
  out.push_back(time_it("export_surfels", 3, [&](int) {
    SurfelExportOptions o;
    o.min_points = map.options().association.min_points;
    (void)write_surfels(map, dir + "/map_surfels.ply", o);
    return 0;
  }));
  out.push_back(time_it("export_mesh", 3, [&](int) {
    auto mesh = map_surface_mesh(map);
    (void)write_mesh_ply(*mesh, dir + "/map_mesh.ply");
    return mesh->faces.size();
  }));
  for (const Stats& s : out) print(s);
  return 0;
}
