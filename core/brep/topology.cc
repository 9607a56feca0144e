#include "core/brep/topology.h"

namespace shellsmooth {

bool Topology::Has(EntityRef ref) const {
  switch (ref.dim) {
    case EntityDim::kVertex: return PointIndex(ref.tag) >= 0;
    case EntityDim::kCurve: return CurveIndex(ref.tag) >= 0;
    case EntityDim::kFace: return SurfaceIndex(ref.tag) >= 0;
    case EntityDim::kNone: return false;
  }
  return false;
}

namespace {
template <typename Entities>
bool Fill(const Entities& entities, EntityDim dim, absl::flat_hash_map<int, int>& map,
          EntityRef* duplicate) {
  map.clear();
  map.reserve(entities.size());
  for (int i = 0; i < static_cast<int>(entities.size()); ++i) {
    if (!map.emplace(entities[i].tag, i).second) {
      if (duplicate != nullptr) *duplicate = {dim, entities[i].tag};
      return false;
    }
  }
  return true;
}
}  // namespace

bool Topology::BuildIndex(EntityRef* duplicate) {
  return Fill(points, EntityDim::kVertex, point_index_, duplicate) &&
         Fill(curves, EntityDim::kCurve, curve_index_, duplicate) &&
         Fill(surfaces, EntityDim::kFace, surface_index_, duplicate);
}

}  // namespace shellsmooth
