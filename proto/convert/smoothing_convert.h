// Conversions between the core's smoothing types and shellsmooth.v1 messages, and between MSH
// documents and v1::MeshDocument (packed arrays on the wire).
#pragma once

#include "absl/status/statusor.h"
#include "core/io/msh_document.h"
#include "core/smooth/smoothing.h"
#include "shellsmooth/v1/mesh.pb.h"
#include "shellsmooth/v1/smoothing.pb.h"

namespace shellsmooth {

// Options from the wire; unset (zero) fields take the core defaults. Errors name the field:
// unknown metric names, a bound without comparison, non-finite values, negative counts.
absl::StatusOr<SmoothOptions> FromProto(const v1::SmoothOptions& in);
// The options in force, every field filled (for the report).
void ToProto(const SmoothOptions& in, v1::SmoothOptions* out);

absl::StatusOr<MetricBound> FromProto(const v1::MetricBound& in);
void ToProto(const MetricBound& in, v1::MetricBound* out);

void ToProto(const ProgressEvent& in, v1::Progress* out);
void ToProto(const SmoothResult& result, const SmoothOptions& options,
             v1::SmoothingReport* out);

// Packed arrays → MSH document (entities, node blocks, element blocks, concatenated as given).
// Errors: xyz not a multiple of 3, node_tags not a multiple of the element type's node count,
// unknown element types, non-finite coordinates — each naming the block.
absl::StatusOr<MshDocument> FromProto(const v1::MeshDocument& in);
v1::MeshDocument ToProto(const MshDocument& in);

// Appends the blocks (and entities, if `in` has any) of `in` to `out` (chunked uploads).
void AppendChunk(const v1::MeshDocument& in, v1::MeshDocument* out);

}  // namespace shellsmooth
