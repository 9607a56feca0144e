// A faceted B-rep initialised for smoothing (paper Table 2 "t_init"): the B-rep itself, a
// bijective parametrisation of every face, the 3D spatial indexes of curves and faces, and the
// uv point-location index of every face. Immutable once built, so one instance can be shared by
// concurrent jobs (the server caches it by content hash).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/common/cancellation.h"
#include "core/param/face_parametrization.h"
#include "core/param/parametrize_face.h"
#include "core/spatial/geometry_index.h"
#include "core/spatial/uv_locator.h"

namespace shellsmooth {

struct PrepareTimings {
  double t_index = 0.0;  // curve and face locators, s
  double t_param = 0.0;  // face parametrisations + uv locators, s
  double t_total = 0.0;  // s
};

struct PreparedGeometry {
  Brep brep;
  GeometryIndex index;
  // Per face (index aligned with brep.faces); empty optional for a face without facets.
  std::vector<std::optional<FaceParametrization>> params;
  std::vector<std::optional<UvLocator>> uv_locators;
  PrepareTimings timings;

  double diagonal = 0.0;  // model length scale (bounding-box diagonal), model units
};

struct PrepareOptions {
  ParamOptions param;
};

// Builds indexes and parametrisations (faces in parallel with oneTBB). Errors name the face or
// curve at fault (non-bijective parametrisation, broken loops, ...); CANCELLED when `cancel`
// is set.
absl::StatusOr<std::shared_ptr<const PreparedGeometry>> PrepareGeometry(
    Brep brep, const PrepareOptions& options = {}, const CancellationToken* cancel = nullptr);

}  // namespace shellsmooth
