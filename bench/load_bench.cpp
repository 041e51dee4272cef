// OBJ load benchmark: parse MB/s at 1 and N threads, triangulation/normals, BVH build, and peak
// memory. Usage: illum_bench_load FILE.obj [repeats]
#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>
#include <vector>

#include "accel/ray_scene.h"
#include "scene/mesh_builder.h"
#include "scene/obj_parser.h"

using namespace illum;

namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    fmt::print(stderr, "usage: {} FILE.obj [repeats]\n", argv[0]);
    return 1;
  }
  const std::filesystem::path path = argv[1];
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const double mb = double(std::filesystem::file_size(path)) / 1e6;
  const int cores = int(std::thread::hardware_concurrency());

  ObjData obj;
  for (int threads : {1, cores}) {
    std::vector<double> t;
    for (int i = 0; i < repeats; ++i) {
      Diagnostics d;
      double t0 = now();
      obj = parseObjFile(path, d, threads);
      t.push_back(now() - t0);
    }
    fmt::print("parse     {} threads: {:.3f} s median of {}, {:.0f} MB/s ({:.1f} MB)\n", threads,
               median(t), repeats, mb / median(t), mb);
  }
  std::vector<double> tm, tb;
  TriangleMesh mesh;
  for (int i = 0; i < repeats; ++i) {
    Diagnostics d;
    double t0 = now();
    mesh = buildTriangleMesh(obj, {});
    tm.push_back(now() - t0);
    double t1 = now();
    RayScene rays;
    rays.addTriangles(mesh.positions, mesh.indices);
    rays.commit(true);
    tb.push_back(now() - t1);
  }
  fmt::print("mesh      {:.3f} s ({} triangles)\n", median(tm), mesh.triangleCount());
  fmt::print("bvh       {:.3f} s (Embree, high quality)\n", median(tb));
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  fmt::print("peak RSS  {:.0f} MiB\n", double(ru.ru_maxrss) / 1024.0);
  return 0;
}
