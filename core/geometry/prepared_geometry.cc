#include "core/geometry/prepared_geometry.h"

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/common/stopwatch.h"
#include "tbb/parallel_for.h"

namespace shellsmooth {
absl::StatusOr<std::shared_ptr<const PreparedGeometry>> PrepareGeometry(
    Brep brep, const PrepareOptions& options, const CancellationToken* cancel) {
  const auto start = SteadyClock::now();
  auto prepared = std::make_shared<PreparedGeometry>();
  prepared->diagonal = brep.Diagonal();

  auto t = SteadyClock::now();
  ASSIGN_OR_RETURN(prepared->index, GeometryIndex::Build(brep));
  prepared->timings.t_index = SecondsSince(t);
  if (IsCancelled(cancel)) return absl::CancelledError("geometry initialisation cancelled");

  t = SteadyClock::now();
  const int num_faces = static_cast<int>(brep.faces.size());
  prepared->params.resize(num_faces);
  prepared->uv_locators.resize(num_faces);
  std::vector<absl::Status> errors(num_faces);
  tbb::parallel_for(0, num_faces, [&](int f) {
    if (IsCancelled(cancel) || brep.faces[f].facets.empty()) return;
    auto param = ParametrizeFace(brep, f, options.param);
    if (!param.ok()) {
      errors[f] = param.status();
      return;
    }
    std::vector<std::array<Vec2, 3>> triangles(param->facets.size());
    for (size_t k = 0; k < param->facets.size(); ++k) {
      for (int i = 0; i < 3; ++i) triangles[k][i] = param->uv[param->facets[k][i]];
    }
    auto locator = UvLocator::Create(triangles, brep.faces[f].tag);
    if (!locator.ok()) {
      errors[f] = locator.status();
      return;
    }
    prepared->params[f] = std::move(*param);
    prepared->uv_locators[f] = std::move(*locator);
  });
  if (IsCancelled(cancel)) return absl::CancelledError("geometry initialisation cancelled");
  for (const absl::Status& s : errors) RETURN_IF_ERROR(s);
  prepared->timings.t_param = SecondsSince(t);
  prepared->brep = std::move(brep);
  prepared->timings.t_total = SecondsSince(start);
  return std::shared_ptr<const PreparedGeometry>(std::move(prepared));
}

}  // namespace shellsmooth
