#include "core/geometry/prepared_geometry.h"

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/common/stopwatch.h"
#include "tbb/parallel_for.h"
#include "tbb/parallel_invoke.h"

namespace shellsmooth {
absl::StatusOr<std::shared_ptr<const PreparedGeometry>> PrepareGeometry(
    Brep brep, const PrepareOptions& options, const CancellationToken* cancel) {
  const auto start = SteadyClock::now();
  auto prepared = std::make_shared<PreparedGeometry>();
  prepared->diagonal = brep.Diagonal();

  // The spatial indexes and the parametrisations only read the B-rep: build them at once, so
  // that the serial tail of one (the largest faces) overlaps the other. Errors as when built one
  // after the other: the index's first, then the first face's in face order.
  const int num_faces = static_cast<int>(brep.faces.size());
  prepared->params.resize(num_faces);
  prepared->uv_locators.resize(num_faces);
  std::vector<absl::Status> errors(num_faces);
  absl::StatusOr<GeometryIndex> index = absl::UnknownError("geometry index not built");
  const auto build_index = [&] {
    const auto t = SteadyClock::now();
    index = GeometryIndex::Build(brep);
    prepared->timings.t_index = SecondsSince(t);
  };
  const auto build_params = [&] {
    const auto t = SteadyClock::now();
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
    prepared->timings.t_param = SecondsSince(t);
  };
  tbb::parallel_invoke(build_index, build_params);
  if (!index.ok()) return index.status();
  prepared->index = *std::move(index);
  if (IsCancelled(cancel)) return absl::CancelledError("geometry initialisation cancelled");
  for (const absl::Status& s : errors) RETURN_IF_ERROR(s);
  prepared->brep = std::move(brep);
  prepared->timings.t_total = SecondsSince(start);
  return std::shared_ptr<const PreparedGeometry>(std::move(prepared));
}

}  // namespace shellsmooth
