#include "client/smooth_flags.h"

#include <cmath>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "client/cli_common.h"
#include "proto/convert/criteria_convert.h"
#include "proto/convert/smoothing_convert.h"

namespace shellsmooth::cli {
namespace {

absl::Status ApplyPrinciple(const std::string& spec, v1::Principle* p) {
  p->Clear();
  if (spec == "winslow") {
    p->set_winslow(1.0);
    return absl::OkStatus();
  }
  for (absl::string_view part : absl::StrSplit(spec, ',', absl::SkipEmpty())) {
    std::pair<std::string, std::string> kv = absl::StrSplit(part, absl::MaxSplits('=', 1));
    double w = 0.0;
    if (!absl::SimpleAtod(kv.second, &w) || !std::isfinite(w) || w < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("--principle: '", std::string(part), "' needs NAME=WEIGHT, WEIGHT >= 0"));
    }
    const std::string name(absl::StripAsciiWhitespace(kv.first));
    if (name == "length") {
      p->set_length(w);
    } else if (name == "area") {
      p->set_area(w);
    } else if (name == "orthogonality") {
      p->set_orthogonality(w);
    } else if (name == "winslow") {
      p->set_winslow(w);
    } else if (name == "area_orthogonality") {
      p->set_area_orthogonality(w);
    } else {
      return absl::InvalidArgumentError(
          absl::StrCat("--principle: unknown principle '", name,
                       "' (length, area, orthogonality, winslow, area_orthogonality)"));
    }
  }
  return absl::OkStatus();
}

// The flags as wire options (the mapping the service applies, FromProto, then turns them into
// SmoothOptions).
absl::StatusOr<v1::SmoothOptions> WireOptionsFromFlags(const SmoothFlags& o) {
  v1::SmoothOptions out;
  if (o.stage == "global") {
    out.set_stage(v1::STAGE_GLOBAL);
  } else if (o.stage == "local") {
    out.set_stage(v1::STAGE_LOCAL);
  } else if (o.stage == "both") {
    out.set_stage(v1::STAGE_BOTH);
  } else {
    return absl::InvalidArgumentError("--stage must be global, local or both");
  }
  if (o.scheme == "local") {
    out.set_scheme(v1::SCHEME_LOCAL);
  } else if (o.scheme == "global") {
    out.set_scheme(v1::SCHEME_GLOBAL);
  } else {
    return absl::InvalidArgumentError("--scheme must be local or global");
  }
  if (o.edge_weights == "capped") {
    out.set_edge_weights(v1::EDGE_WEIGHTS_CAPPED);
  } else if (o.edge_weights == "uniform") {
    out.set_edge_weights(v1::EDGE_WEIGHTS_UNIFORM);
  } else if (o.edge_weights == "paper") {
    out.set_edge_weights(v1::EDGE_WEIGHTS_INVERSE_SQUARE);
  } else {
    return absl::InvalidArgumentError("--edge-weights must be capped, uniform or paper");
  }
  if (o.size_field == "input") {
    out.set_size_field(v1::SIZE_FIELD_INPUT);
  } else if (o.size_field == "uniform") {
    out.set_size_field(v1::SIZE_FIELD_UNIFORM);
  } else if (!o.size_field.empty()) {
    return absl::InvalidArgumentError("--size-field must be input or uniform");
  }
  if (!o.principle.empty()) {
    if (absl::Status s = ApplyPrinciple(o.principle, out.mutable_principle()); !s.ok()) return s;
  }
  out.set_iterations(o.iterations);
  out.set_layers(o.layers);
  out.set_distance(o.distance);
  out.set_no_lift(o.no_lift);
  if (o.min_edge_ratio) out.set_min_edge_ratio(*o.min_edge_ratio);
  if (o.max_move) out.set_max_move(*o.max_move);
  out.set_constraints_never_worse(o.constraints_never_worse);
  if (o.max_face_valence) out.set_max_face_node_valence(*o.max_face_valence);
  out.set_local_iterations(o.local_iterations);
  if (!o.target.empty()) {
    auto t = ParseMetricBound(o.target, "--target");
    if (!t.ok()) return t.status();
    *out.mutable_target() = *t;
  }
  if (!o.criteria.empty()) {
    if (!o.target.empty()) {
      return absl::InvalidArgumentError(
          "--criteria and --target exclude each other (a criteria set replaces the target)");
    }
    auto set = ResolveCriteriaArgument(o.criteria);
    if (!set.ok()) return set.status();
    ToProto(*set, out.mutable_criteria());
  }
  for (const std::string& c : o.constraints) {
    auto b = ParseMetricBound(c, "--constraint");
    if (!b.ok()) return b.status();
    *out.add_constraints() = *b;
  }
  for (const std::string& spec : o.thresholds) {
    quality::Thresholds scratch;
    if (absl::Status s = ApplyThreshold(spec, &scratch); !s.ok()) return s;
    const size_t eq = spec.find('=');
    auto m = quality::MetricFromName(std::string(absl::StripAsciiWhitespace(spec.substr(0, eq))));
    v1::MetricBound* b = out.add_thresholds();
    b->set_metric(std::string(quality::MetricName(*m)));
    b->set_comparison(quality::MetricDirection(*m) == quality::Direction::kHigherIsBetter
                          ? v1::MetricBound::COMPARISON_GREATER
                          : v1::MetricBound::COMPARISON_LESS);
    b->set_value(scratch.Get(*m));
  }
  return out;
}

// The core's validation errors start with the option's name ("theta_max_deg must be ...");
// prefixes the flag that sets it, so the message names what the user typed.
absl::Status NameTheFlag(const absl::Status& status) {
  static constexpr std::pair<const char*, const char*> kFlagOf[] = {
      {"iterations", "--iterations"},
      {"local_iterations", "--local-iterations"},
      {"convergence", "--convergence"},
      {"theta_max_deg", "--theta-max"},
      {"min_edge_ratio", "--min-edge-ratio"},
      {"max_move", "--max-move"},
      {"max_face_node_valence", "--max-face-valence"},
      {"layers", "--layers"},
      {"distance", "--distance"},
      {"principle", "--principle"},
  };
  for (const auto& [field, flag] : kFlagOf) {
    if (absl::StartsWith(status.message(), absl::StrCat(field, " ")) ||
        absl::StartsWith(status.message(), absl::StrCat(field, ":"))) {
      return absl::Status(status.code(), absl::StrCat(flag, ": ", status.message()));
    }
  }
  return status;
}

}  // namespace

absl::StatusOr<v1::MetricBound> ParseMetricBound(const std::string& text, const char* flag) {
  const size_t at = text.find_first_of("<>");
  if (at == std::string::npos) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, " '", text, "': expected METRIC<VALUE or METRIC>VALUE"));
  }
  v1::MetricBound b;
  b.set_metric(std::string(absl::StripAsciiWhitespace(text.substr(0, at))));
  b.set_comparison(text[at] == '<' ? v1::MetricBound::COMPARISON_LESS
                                   : v1::MetricBound::COMPARISON_GREATER);
  double v = 0.0;
  const std::string value(absl::StripAsciiWhitespace(text.substr(at + 1)));
  if (!absl::SimpleAtod(value, &v) || !std::isfinite(v)) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, " '", text, "': '", value, "' is not a finite number"));
  }
  b.set_value(v);
  if (!quality::MetricFromName(b.metric()).has_value()) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, " '", text, "': unknown metric '", b.metric(), "'"));
  }
  return b;
}

absl::StatusOr<SmoothOptions> SmoothOptionsFromFlags(const SmoothFlags& flags) {
  absl::StatusOr<v1::SmoothOptions> wire = WireOptionsFromFlags(flags);
  if (!wire.ok()) return wire.status();
  absl::StatusOr<SmoothOptions> options = FromProto(*wire);
  if (!options.ok()) return NameTheFlag(options.status());
  // On the wire 0 means "default"; a flag given as 0 is that value, checked by the core rule.
  if (flags.convergence) options->global.convergence = *flags.convergence;
  if (flags.theta_max) options->global.theta_max_deg = *flags.theta_max;
  if (absl::Status s = ValidateSmoothOptions(*options); !s.ok()) return NameTheFlag(s);
  return options;
}

void AddSmoothFlags(CLI::App* cmd, SmoothFlags* o) {
  const SmoothOptions defaults;
  cmd->add_option("--stage", o->stage, "global | local | both")->capture_default_str();
  cmd->add_option("--scheme", o->scheme, "local (Gauss–Seidel) | global (sparse system)")
      ->capture_default_str();
  cmd->add_option("--edge-weights", o->edge_weights,
                  "Edge-stage Laplacian weights: capped (1, falling as 1/l^2 beyond sqrt(2) x "
                  "the curve spacing) | uniform (1) | paper (1/l^2)")
      ->capture_default_str();
  cmd->add_option("--size-field", o->size_field,
                  absl::StrCat("Global: element size the face principle aims for: input (the "
                               "input's local size, smoothed: a graded mesh stays graded) | "
                               "uniform (equal sizes, Knupp as published; default ",
                               defaults.global.size_field == SizeField::kInput ? "input"
                                                                               : "uniform",
                               ")"));
  cmd->add_option("--principle", o->principle,
                  "Face principle weights, e.g. length=1,area=0.01,orthogonality=0.01 | winslow");
  cmd->add_option("--iterations", o->iterations,
                  absl::StrCat("Global iterations (global.iterations; default ",
                               defaults.global.iterations, ")"));
  auto* layers = cmd->add_option("--layers", o->layers,
                                 "Smooth only face nodes within K element layers of the edges");
  cmd->add_option("--distance", o->distance,
                  "Smooth only face nodes within this distance of the edges (model units)")
      ->excludes(layers);
  cmd->add_flag("--no-lift", o->no_lift, "Keep edge nodes on the polylines (no Hermite lift)");
  cmd->add_option("--convergence", o->convergence,
                  absl::StrCat("Global: a curve / face converges when its largest move is below "
                               "this fraction of the local element size (default ",
                               defaults.global.convergence, ")"));
  cmd->add_option("--theta-max", o->theta_max,
                  absl::StrCat("Global: edge nodes whose angle prev-node-next is below this stay "
                               "fixed (degrees, default ",
                               defaults.global.theta_max_deg, ")"));
  cmd->add_option("--min-edge-ratio", o->min_edge_ratio,
                  absl::StrCat("Global and local: no element's shortest edge below this fraction "
                               "of its input length (default ",
                               defaults.min_edge_ratio, ", 0 = off)"));
  cmd->add_option("--max-move", o->max_move,
                  "Global and local: no node ends farther than F x its local element size (the "
                  "mean length of its input edges) from where it started; along the curve for "
                  "curve nodes (default off)");
  cmd->add_option("--max-face-valence", o->max_face_valence,
                  absl::StrCat("Global: face nodes with more elements than this (fan apexes) "
                               "stay put (default ",
                               defaults.global.max_face_node_valence, ", 0 = no limit)"));
  cmd->add_option("--target", o->target, "Local stage target, e.g. \"taper<0.5\"");
  cmd->add_option("--criteria", o->criteria,
                  "Local stage quality criteria set in place of --target: a preset (nx-nastran, "
                  "abaqus, lsdyna-crash) or a criteria file (JSON; docs/cli.md)");
  cmd->add_flag("--constraints-never-worse", o->constraints_never_worse,
                "Local: no move may make an element worse in a constraint it already fails "
                "(default: only the constraints that held are protected)");
  cmd->add_option("--constraint", o->constraints,
                  "Local stage constraint, e.g. \"min_angle>30\"; repeatable");
  cmd->add_option("--local-iterations", o->local_iterations,
                  absl::StrCat("Local iterations (local.iterations; default ",
                               defaults.local.iterations, ")"));
  cmd->add_option("--threshold", o->thresholds, "Report threshold NAME=VALUE; repeatable");
}

}  // namespace shellsmooth::cli
