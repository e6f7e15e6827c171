// STL (ascii and binary) and OBJ meshes (estimator/model/mesh.h), then what a task does with a
// mesh: merge_coplanar_triangles and validate_polyhedron. The first byte picks the format.
// Properties: only cfid::InputError escapes; a parsed mesh's triangles index its vertices.
#include <string>

#include "common/errors.h"
#include "estimator/model/mesh.h"
#include "tests/fuzz/fuzz_util.h"

using namespace cfid;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const bool obj = data[0] & 1;
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    const model::TriangleMesh mesh =
        obj ? model::parse_obj(bytes, "fuzz.obj") : model::parse_stl(bytes, "fuzz.stl");
    const int n = static_cast<int>(mesh.vertices.size());
    for (const auto& t : mesh.triangles)
      for (int v : t) CFID_FUZZ_CHECK(v >= 0 && v < n);
    const model::Polyhedron poly = model::merge_coplanar_triangles(mesh, "fuzz");
    model::validate_polyhedron(poly, "fuzz");
  } catch (const InputError&) {
  }
  return 0;
}
