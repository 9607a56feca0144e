// SmoothOptions.select (v1::ElementSelection) <-> core ElementSelection
// (core/selection/element_selection.h). Node and element ids stay ids here: the server resolves
// them on the decoded upload.
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "core/selection/element_selection.h"
#include "shellsmooth/v1/smoothing.pb.h"

namespace shellsmooth {

// The selection of `in`, its label (messages) `field` + "." + the field given
// ("spec.options.select.part_ids"). part_ids become pid= items (decimal), as the CLI's pid=.
// INVALID_ARGUMENT naming `field` unless exactly one field is non-empty, or for an empty name.
absl::StatusOr<ElementSelection> FromProto(const v1::ElementSelection& in, const std::string& field);

// The wire form of a parsed selection (pid= items as part_names, element ids read already).
void ToProto(const ElementSelection& in, v1::ElementSelection* out);

}  // namespace shellsmooth
