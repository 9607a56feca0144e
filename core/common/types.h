// Basic geometric types shared by the whole core.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace shellsmooth {

using Vec2 = Eigen::Vector2d;  // a point in a face's parameter (uv) space
using Vec3 = Eigen::Vector3d;  // a point in model space, model units

// Dimension of a B-rep entity: 0 vertex (gmsh "point"), 1 curve, 2 face (gmsh "surface").
// -1 marks a mesh node that is not classified on any entity (e.g. read from Nastran).
enum class EntityDim : int8_t { kNone = -1, kVertex = 0, kCurve = 1, kFace = 2 };

// "vertex", "curve", "face", or "no entity" (for messages).
inline const char* EntityDimName(EntityDim dim) {
  switch (dim) {
    case EntityDim::kVertex:
      return "vertex";
    case EntityDim::kCurve:
      return "curve";
    case EntityDim::kFace:
      return "face";
    case EntityDim::kNone:
      break;
  }
  return "no entity";
}

// Reference to one B-rep entity by dimension and tag (the tags of the input files).
struct EntityRef {
  EntityDim dim = EntityDim::kNone;
  int tag = 0;
  friend bool operator==(const EntityRef&, const EntityRef&) = default;
};

}  // namespace shellsmooth
