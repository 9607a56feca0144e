// What SmoothFace (core/smooth/face_smoother.h) derives from a patch before it moves anything:
// adjacency, the free set, the Knupp stencils of the free nodes, the non-dimensional frame.
// Internal to core/smooth.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/smooth/face_smoother.h"
#include "core/smooth/knupp_stencil.h"

namespace shellsmooth::face_smoothing {

// Everything SmoothFace derives from the patch before it moves anything.
struct Prepared {
  std::vector<int32_t> free;       // free node ids, ascending
  std::vector<int32_t> slot;       // node → index in `free`, or -1
  std::vector<int32_t> st_offset;  // per free slot: range in st_nodes / st_weights
  std::vector<int32_t> st_nodes;
  std::vector<DerivativeWeights> st_weights;
  std::vector<DerivativeWeights> st_center;  // per free slot
  std::vector<int32_t> ne_offset;            // node → adjacent elements (CSR)
  std::vector<int32_t> ne_elements;
  std::vector<int32_t> active_elements;  // elements with at least one free node
  std::vector<double> local_size;        // per node: mean incident edge length, model units
  double reference_length = 1.0;
  Vec2 origin = Vec2::Zero();
  int topologies = 0;
};

// The patch and options are consistent (sizes, indices, finite values, option ranges); errors
// name what is wrong.
absl::Status ValidateInput(const FacePatch& patch, const FaceSmoothOptions& o);

// The Prepared data of a valid patch. Errors: InvalidArgument for a free node connected to no
// fixed node (singular problem), a zero mean edge length, a node fan no stencil exists for.
absl::StatusOr<Prepared> Prepare(const FacePatch& patch, const FaceSmoothOptions& o);

}  // namespace shellsmooth::face_smoothing
