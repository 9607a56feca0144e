#include "core/smooth/global_options.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace shellsmooth {
namespace {

absl::Status OutOfRange(const char* field, const char* range, double value) {
  return absl::InvalidArgumentError(absl::StrCat(field, " must be ", range, ", got ", value));
}

}  // namespace

absl::Status ValidateGlobalSmoothOptions(const GlobalSmoothOptions& o) {
  if (o.iterations < 1 || o.iterations > kMaxGlobalIterations) {
    return absl::InvalidArgumentError(absl::StrCat("iterations must be in [1, ",
                                                   kMaxGlobalIterations, "], got ",
                                                   o.iterations));
  }
  if (!(o.convergence > 0.0 && o.convergence < 1.0)) {
    return OutOfRange("convergence", "in (0, 1)", o.convergence);
  }
  if (!(o.theta_max_deg > 0.0 && o.theta_max_deg <= 180.0)) {
    return OutOfRange("theta_max_deg", "in (0, 180] degrees", o.theta_max_deg);
  }
  if (!(o.beta >= 0.0) || !std::isfinite(o.beta)) return OutOfRange("beta", ">= 0", o.beta);
  const KnuppWeights& p = o.principle;
  for (double w : {p.length, p.area, p.orthogonality, p.winslow, p.area_orthogonality}) {
    if (!std::isfinite(w) || w < 0) {
      return absl::InvalidArgumentError("principle: weights must be finite and >= 0");
    }
  }
  if (p.length + p.area + p.orthogonality + p.winslow + p.area_orthogonality <= 0) {
    return absl::InvalidArgumentError("principle: all weights are zero");
  }
  if (o.size_field != SizeField::kInput && o.size_field != SizeField::kUniform) {
    return absl::InvalidArgumentError("size_field: unknown value");
  }
  if (o.layers < 0) return OutOfRange("layers", ">= 0", o.layers);
  if (!(o.distance >= 0.0) || !std::isfinite(o.distance)) {
    return OutOfRange("distance", ">= 0 (model units)", o.distance);
  }
  if (!(o.min_edge_length >= 0.0) || !std::isfinite(o.min_edge_length)) {
    return OutOfRange("min_edge_length", ">= 0 (model units)", o.min_edge_length);
  }
  if (!(o.edge_face_follow >= 0.0 && o.edge_face_follow < 1.0)) {
    return OutOfRange("edge_face_follow", "in [0, 1)", o.edge_face_follow);
  }
  if (!(o.edge_extrapolation >= 0.0) || !std::isfinite(o.edge_extrapolation)) {
    return OutOfRange("edge_extrapolation", ">= 0", o.edge_extrapolation);
  }
  if (o.face_picard_iterations < 0) {
    return OutOfRange("face_picard_iterations", ">= 0", o.face_picard_iterations);
  }
  if (o.max_face_node_valence < 0) {
    return OutOfRange("max_face_node_valence", ">= 0 (0 = no limit)", o.max_face_node_valence);
  }
  return ValidateMinEdgeRatio(o.min_edge_ratio);
}

}  // namespace shellsmooth
