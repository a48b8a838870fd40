// A group of a render store read back (schemas/RENDER_STORE.md): its attributes; its dims, from the
// attributes and the first extents of the arrays that define them, each bounded before anything
// is read; its arrays' specs, checked against the layout table; whole arrays and frame chunks.
// The exporters, `render compare` and the viewer read stores through it.
#pragma once

#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "render/embree_renderer.h"
#include "render/render_store_layout.h"
#include "zarr/zarr_store.h"

namespace vrg {

class RenderGroup {
 public:
  // `attrs` are the group's .zattrs as read already (ReadAttributes), or null to read them.
  static StatusOr<RenderGroup> Open(const ZarrStore& store, const std::string& group,
                                    nlohmann::json attrs = nullptr);

  const ZarrStore& store() const { return store_; }
  const std::string& name() const { return name_; }
  const nlohmann::json& attributes() const { return attrs_; }
  const RenderStoreDims& dims() const { return dims_; }
  // "STORE/GROUP/ARRAY", for messages.
  std::string Path(RenderArray id) const;

  // The array's spec, checked against the render-store table for this group's dims.
  StatusOr<ZarrArraySpec> Spec(RenderArray id) const;
  // The single chunk of a per-video array, or frame k's chunk (view `view` of the images).
  StatusOr<std::string> Whole(RenderArray id, const ZarrArraySpec& spec) const;
  StatusOr<std::string> Frame(RenderArray id, const ZarrArraySpec& spec, int64_t k,
                              int64_t view = 0) const;

 private:
  RenderGroup(ZarrStore store, std::string name, nlohmann::json attrs)
      : store_(std::move(store)), name_(std::move(name)), attrs_(std::move(attrs)) {}
  Status ReadDims();

  ZarrStore store_;
  std::string name_;
  nlohmann::json attrs_;
  RenderStoreDims dims_;
};

// View v of frame k: its RGB, depth, mask and NOCS (half floats) into `out`.
Status ReadRenderedView(const RenderGroup& group, int64_t k, int64_t v, ViewImages* out);

// The render groups (schema vrg.render/1) of a store, sorted by name.
std::vector<std::string> RenderGroups(const ZarrStore& store);

// A chunk's bytes as values of T (little-endian, as the store writes them).
template <typename T>
std::vector<T> ChunkValues(const std::string& bytes) {
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

}  // namespace vrg
