// B-rep topology as declared by a Gmsh `$Entities` section: points, curves, surfaces (and
// volumes, kept only so files can be written back unchanged). Shared by the geometry file and
// the mesh file of a case (same tags).
#pragma once

#include <array>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "core/common/types.h"

namespace shellsmooth {

struct BoundingBox {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
};

struct PointEntity {
  int tag = 0;
  Vec3 xyz = Vec3::Zero();  // model units
  std::vector<int> physical_tags;
};

struct CurveEntity {
  int tag = 0;
  BoundingBox box;
  std::vector<int> physical_tags;
  // Bounding point tags with sign as in the file: +p is the start point, -p the end point.
  // A closed curve lists the same point twice (p, -p). Empty for a curve without end points.
  std::vector<int> bounding_points;
};

struct SurfaceEntity {
  int tag = 0;
  BoundingBox box;
  std::vector<int> physical_tags;
  // Bounding curve tags with orientation sign as in the file. A seam curve appears twice,
  // once with each sign.
  std::vector<int> bounding_curves;
};

struct VolumeEntity {
  int tag = 0;
  BoundingBox box;
  std::vector<int> physical_tags;
  std::vector<int> bounding_surfaces;  // signed
};

// The entity lists, in file order, plus tag -> index lookups (call BuildIndex() after filling).
struct Topology {
  std::vector<PointEntity> points;
  std::vector<CurveEntity> curves;
  std::vector<SurfaceEntity> surfaces;
  std::vector<VolumeEntity> volumes;

  // Index into `points`/`curves`/`surfaces` by tag, or -1 when no such entity exists.
  int PointIndex(int tag) const { return Find(point_index_, tag); }
  int CurveIndex(int tag) const { return Find(curve_index_, tag); }
  int SurfaceIndex(int tag) const { return Find(surface_index_, tag); }
  bool Has(EntityRef ref) const;

  // Rebuilds the tag lookups. Returns false when a tag is duplicated within one dimension
  // (the caller reports it); `duplicate` then receives the offending (dim, tag).
  bool BuildIndex(EntityRef* duplicate = nullptr);

  bool empty() const { return points.empty() && curves.empty() && surfaces.empty(); }

 private:
  static int Find(const absl::flat_hash_map<int, int>& map, int tag) {
    auto it = map.find(tag);
    return it == map.end() ? -1 : it->second;
  }
  absl::flat_hash_map<int, int> point_index_, curve_index_, surface_index_;
};

}  // namespace shellsmooth
