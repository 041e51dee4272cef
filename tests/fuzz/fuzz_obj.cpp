// OBJ parser, `call` included, and the free-form surfaces' tessellation: the input's first
// file is main.obj, the others (`@@ NAME` lines, fuzz_support.h) are files it may call.
// Property: the result and the warnings do not depend on how the text is cut into chunks and
// threads (obj_parser.h), and neither do the surfaces' triangles.
#include <cstring>

#include "fuzz_support.h"
#include "scene/freeform_surfaces.h"
#include "scene/obj_parser.h"

namespace illum::fuzz {

namespace {

template <class T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

std::vector<std::string> messages(const Diagnostics& d) {
  std::vector<std::string> out;
  for (const Diagnostic& x : d.all()) out.push_back(Diagnostics::format(x));
  return out;
}

}  // namespace

int fuzzObj(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const auto files = splitFiles(input, "main.obj");
  const std::string main = privateFolder().write(files).string();

  Diagnostics one;
  ObjParseOptions single;
  single.threads = 1;
  ObjData a = parseObjText(files[0].text, main, one, single);

  // Many small chunks on several threads (the parse of a large file, in miniature).
  setObjChunkSizeForTesting(16);
  Diagnostics many;
  ObjParseOptions chunked;
  chunked.threads = 3;
  ObjData b = parseObjText(files[0].text, main, many, chunked);
  setObjChunkSizeForTesting(size_t(1) << 20);

  if (!sameBytes(a.positions, b.positions) || !sameBytes(a.texcoords, b.texcoords) ||
      !sameBytes(a.normals, b.normals) || a.faces.size() != b.faces.size() ||
      a.corners.size() != b.corners.size() || a.lines.size() != b.lines.size() ||
      a.materialNames != b.materialNames || a.groupSets != b.groupSets || a.files != b.files)
    propertyFailed("the OBJ parse depends on the chunking");
  for (size_t i = 0; i < a.corners.size(); ++i)
    if (a.corners[i].v != b.corners[i].v || a.corners[i].vt != b.corners[i].vt ||
        a.corners[i].vn != b.corners[i].vn)
      propertyFailed("the OBJ parse's corners depend on the chunking");
  if (messages(one) != messages(many)) propertyFailed("the OBJ warnings depend on the chunking");

  // The surfaces read from the kept statements, from either parse.
  const FreeFormResult ra = tessellateSurfaces(a, one), rb = tessellateSurfaces(b, many);
  if (ra.surfaces != rb.surfaces || ra.dropped != rb.dropped || ra.triangles != rb.triangles ||
      !sameBytes(a.positions, b.positions) || a.corners.size() != b.corners.size() ||
      messages(one) != messages(many))
    propertyFailed("the free-form surfaces depend on the chunking");

  // Count mode (illum info) over the same text.
  Diagnostics counted;
  single.storeFaces = false;
  (void)parseObjText(files[0].text, main, counted, single);
  return 0;
}

}  // namespace illum::fuzz

ILLUM_FUZZ_TARGET(fuzzObj)
