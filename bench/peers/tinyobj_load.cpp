// The load peer of `illum info` (issue #7, target 4): tinyobjloader (Debian's
// libtinyobjloader-dev) reading an OBJ and its MTL files as a whole process, then printing the
// counts, as a user of that library would. Built and run by bench/info_peer_bench.sh; never
// part of the build, ctest or CI.
#include <tiny_obj_loader.h>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: tinyobj_load FILE.obj\n");
    return 2;
  }
  const std::string path = argv[1];
  const size_t slash = path.find_last_of('/');
  tinyobj::ObjReaderConfig config;
  config.mtl_search_path = slash == std::string::npos ? "./" : path.substr(0, slash + 1);
  config.triangulate = true;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, config)) {
    std::fprintf(stderr, "tinyobj_load: %s\n", reader.Error().c_str());
    return 1;
  }
  size_t triangles = 0;
  for (const tinyobj::shape_t& s : reader.GetShapes()) triangles += s.mesh.num_face_vertices.size();
  std::printf("%zu vertices, %zu triangles, %zu shapes, %zu materials\n",
              reader.GetAttrib().vertices.size() / 3, triangles, reader.GetShapes().size(),
              reader.GetMaterials().size());
  return 0;
}
