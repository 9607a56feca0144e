#include "proto/convert/criteria_convert.h"

#include <fstream>
#include <sstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "proto/convert/json.h"

namespace shellsmooth {

absl::StatusOr<quality::CriteriaSet> FromProto(const v1::QualityCriteria& in) {
  if (!in.preset().empty() && in.criteria_size() > 0) {
    return absl::InvalidArgumentError("criteria: give either preset or criteria, not both");
  }
  if (!in.preset().empty()) {
    auto preset = quality::CriteriaPreset(in.preset());
    if (!preset.ok()) return absl::InvalidArgumentError(std::string(preset.status().message()));
    return preset;
  }
  quality::CriteriaSet set;
  set.name = in.name();
  for (int i = 0; i < in.criteria_size(); ++i) {
    const v1::Criterion& c = in.criteria(i);
    const std::string at = absl::StrCat("criteria[", i, "]");
    quality::Criterion out;
    if (c.metric().empty()) {
      return absl::InvalidArgumentError(absl::StrCat(at, ": 'metric' is missing"));
    }
    const auto metric = quality::MetricFromName(c.metric());
    if (!metric) {
      return absl::InvalidArgumentError(
          absl::StrCat(at, ": unknown metric '", c.metric(),
                       "' (distortion, taper, skew, warp, min_angle, max_angle, aspect_ratio, "
                       "scaled_jacobian, min_edge_length)"));
    }
    out.metric = *metric;
    if (!c.has_fail()) {
      return absl::InvalidArgumentError(
          absl::StrCat(at, " (", c.metric(), "): 'fail' (the failure threshold) is missing"));
    }
    out.fail = c.fail();
    if (c.has_good()) out.good = c.good();
    if (c.has_weight()) out.weight = c.weight();
    if (!c.elements().empty()) {
      const auto kind = quality::ElementKindFromName(c.elements());
      if (!kind) {
        return absl::InvalidArgumentError(absl::StrCat(at, " (", c.metric(),
                                                       "): unknown elements '", c.elements(),
                                                       "' (all, quads, triangles)"));
      }
      out.elements = *kind;
    }
    set.criteria.push_back(out);
  }
  absl::Status valid = quality::ValidateCriteria(set);
  if (!valid.ok()) return valid;
  return set;
}

void ToProto(const quality::Criterion& in, v1::Criterion* out) {
  out->Clear();
  out->set_metric(std::string(quality::MetricName(in.metric)));
  out->set_fail(in.fail);
  if (in.good) out->set_good(*in.good);
  out->set_weight(in.weight);
  out->set_elements(std::string(quality::ElementKindName(in.elements)));
}

void ToProto(const quality::CriteriaSet& in, v1::QualityCriteria* out) {
  out->Clear();
  out->set_name(in.name);
  for (const quality::Criterion& c : in.criteria) ToProto(c, out->add_criteria());
}

void ToProto(const quality::CriteriaSet& set, const CriteriaResult& result,
             v1::CriteriaReport* out) {
  out->Clear();
  out->set_name(set.name);
  for (size_t i = 0; i < set.criteria.size(); ++i) {
    v1::CriterionCount* c = out->add_criteria();
    ToProto(set.criteria[i], c->mutable_criterion());
    if (i < result.before.failing.size()) c->set_failing_before(result.before.failing[i]);
    if (i < result.after.failing.size()) c->set_failing_after(result.after.failing[i]);
  }
  out->set_failing_any_before(result.before.failing_any);
  out->set_failing_any_after(result.after.failing_any);
  out->set_quality_index_before(result.before.quality_index);
  out->set_quality_index_after(result.after.quality_index);
}

absl::StatusOr<quality::CriteriaSet> CriteriaFromJson(const std::string& json) {
  v1::QualityCriteria message;
  absl::Status parsed = FromJson(json, &message);
  if (!parsed.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("criteria file: ", parsed.message()));
  }
  auto set = FromProto(message);
  if (!set.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("criteria file: ", set.status().message()));
  }
  return set;
}

absl::StatusOr<quality::CriteriaSet> ResolveCriteriaArgument(const std::string& preset_or_file) {
  for (const std::string& name : quality::CriteriaPresetNames()) {
    if (preset_or_file == name) return quality::CriteriaPreset(name);
  }
  std::ifstream in(preset_or_file, std::ios::binary);
  if (!in) {
    std::string known;
    for (const std::string& name : quality::CriteriaPresetNames()) {
      absl::StrAppend(&known, known.empty() ? "" : ", ", name);
    }
    return absl::InvalidArgumentError(absl::StrCat("--criteria: '", preset_or_file,
                                                   "' is neither a preset (", known,
                                                   ") nor a readable file"));
  }
  std::ostringstream text;
  text << in.rdbuf();
  auto set = CriteriaFromJson(text.str());
  if (!set.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--criteria ", preset_or_file, ": ", set.status().message()));
  }
  return set;
}

}  // namespace shellsmooth
