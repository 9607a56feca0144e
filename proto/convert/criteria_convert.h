// Conversions between the core's quality criteria sets (core/quality/criteria.h) and
// shellsmooth.v1.QualityCriteria / CriteriaReport, and the criteria file of `--criteria FILE`
// (the JSON form of QualityCriteria; docs/cli.md "Criteria files").
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "core/pipeline/smooth_mesh.h"
#include "core/quality/criteria.h"
#include "shellsmooth/v1/smoothing.pb.h"

namespace shellsmooth {

// The set a message names: its preset (CriteriaPreset), or its criteria. Checked by
// ValidateCriteria. InvalidArgument naming the criterion index and field: both or neither of
// preset and criteria given, an unknown preset, metric or elements name, a missing fail.
absl::StatusOr<quality::CriteriaSet> FromProto(const v1::QualityCriteria& in);
// The set in force: its name and every criterion (preset empty).
void ToProto(const quality::CriteriaSet& in, v1::QualityCriteria* out);
void ToProto(const quality::Criterion& in, v1::Criterion* out);

// The report's criteria section.
void ToProto(const quality::CriteriaSet& set, const CriteriaResult& result,
             v1::CriteriaReport* out);

// A criteria file's text (JSON of QualityCriteria, unknown fields rejected) → the set; errors as
// FromProto, or the JSON parser's, prefixed "criteria file: ".
absl::StatusOr<quality::CriteriaSet> CriteriaFromJson(const std::string& json);

// `--criteria` of the CLI: a preset name, else the path of a criteria file (read and parsed with
// CriteriaFromJson; errors name the file).
absl::StatusOr<quality::CriteriaSet> ResolveCriteriaArgument(const std::string& preset_or_file);

}  // namespace shellsmooth
