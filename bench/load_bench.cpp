// OBJ load benchmark. Usage: illum_bench_load FILE.obj [repeats]
//  - `illum info FILE` as a whole process (start-up, dynamic linking, load, exit): wall median,
//    CPU and peak RSS; `illum --version` the same way, for the part that is start-up alone.
//  - the part after main() (load, print, exit), without start-up and dynamic linking: info's
//    median minus --version's (both link the same libraries and exit the same way).
//  - OBJ parse MB/s at 1 and N threads, triangle mesh, Embree BVH build, peak RSS in-process.
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>
#include <vector>

#include "accel/ray_scene.h"
#include "bench_timing.h"
#include "scene/mesh_builder.h"
#include "scene/obj_parser.h"

extern char** environ;

using namespace illum;
using bench::median;
using bench::now;

namespace {

struct Run {
  double wall = 0, cpu = 0, peakMiB = 0;
};
struct Runs {
  std::vector<double> wall, cpu, peak;
  void add(const Run& r) {
    wall.push_back(r.wall);
    cpu.push_back(r.cpu);
    peak.push_back(r.peakMiB);
  }
  std::string text() const {
    return fmt::format("wall {:.3f} s (min {:.3f}), CPU {:.3f} s, peak RSS {:.0f} MiB",
                       median(wall), *std::min_element(wall.begin(), wall.end()), median(cpu),
                       median(peak));
  }
};

Run reap(pid_t pid, double t0) {
  int status = 0;
  rusage ru{};
  ::wait4(pid, &status, 0, &ru);
  Run r;
  r.wall = now() - t0;
  r.cpu = double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
          1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  r.peakMiB = double(ru.ru_maxrss) / 1024.0;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    fmt::print(stderr, "warning: child exited with status {}\n", status);
  return r;
}

// A whole process, stdout to /dev/null.
Run spawnRun(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  double t0 = now();
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) {
    fmt::print(stderr, "cannot run {}\n", args[0]);
    std::exit(1);
  }
  posix_spawn_file_actions_destroy(&fa);
  return reap(pid, t0);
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
  const std::string illum =
      (std::filesystem::read_symlink("/proc/self/exe").parent_path() / "illum").string();

  // Processes first: nothing of this process (threads, big heap) is inherited by the forks.
  Runs version, info;
  for (int i = 0; i < repeats; ++i) {
    version.add(spawnRun({illum, "--version"}));
    info.add(spawnRun({illum, "info", path.string()}));
  }
  fmt::print("illum --version, whole process: {}\n", version.text());
  fmt::print("illum info FILE, whole process: {}\n", info.text());
  fmt::print("info after main() (info - --version): wall {:.3f} s, CPU {:.3f} s\n",
             median(info.wall) - median(version.wall), median(info.cpu) - median(version.cpu));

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
  fmt::print("peak RSS  {:.0f} MiB (this process)\n", double(ru.ru_maxrss) / 1024.0);
  return 0;
}
