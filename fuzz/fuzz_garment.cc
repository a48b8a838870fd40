// libFuzzer target: garment files: `garment import` of OBJ and glTF/GLB (tinyobjloader and
// tinygltf behind our checks), and ReadGarmentGlb of our own format. The first byte picks the
// extension (.obj, .glb, .gltf), the rest is the file.
#include <cstdint>
#include <string>

#include "fuzz/fuzz_tree.h"
#include "sim/garment/garment_gltf.h"
#include "sim/garment/garment_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* kNames[] = {"g.obj", "g.glb", "g.gltf"};
  const std::string name = kNames[data[0] % 3];
  vrg::fuzz::FileTree files(name, data + 1, size - 1);
  const std::string path = files.root() + "/" + name;
  vrg::ImportOptions o;
  o.category = vrg::Category::kSkirt;
  o.canonical_box = vrg::Box3d({-10, -10, -10}, {10, 10, 10});
  o.max_vertices = 2000;
  (void)vrg::ImportGarmentMesh(path, o);
  if (name != "g.obj") (void)vrg::ReadGarmentGlb(path);
  return 0;
}
