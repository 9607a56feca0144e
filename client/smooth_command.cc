#include "client/smooth_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "client/cli_common.h"
#include "client/html_report.h"
#include "client/remote/remote_client.h"
#include "client/report_table.h"
#include "core/common/atomic_file.h"
#include "core/geometry/prepared_geometry.h"
#include "core/io/mesh_files.h"
#include "core/smooth/smoothing.h"
#include "proto/convert/json.h"
#include "proto/convert/smoothing_convert.h"

namespace shellsmooth::cli {
namespace {

// Live progress: an aligned table on a terminal, plain key=value lines otherwise.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool quiet) : quiet_(quiet), tty_(::isatty(STDERR_FILENO) != 0) {}

  void Print(const v1::Progress& p) {
    if (quiet_) return;
    if (tty_) {
      if (!header_) {
        std::cerr << absl::StrFormat("%-7s %5s %8s %8s %8s %10s %9s %9s %8s\n", "stage", "iter",
                                     "curves", "faces", "failing", "max move", "min dist",
                                     "mean dist", "time");
        header_ = true;
      }
      std::cerr << absl::StrFormat("%-7s %5d %8d %8d %8d %9.2f%% %9.4f %9.4f %7.2fs\n",
                                   p.stage(), p.iteration(), p.active_curves(),
                                   p.active_faces(), p.failing(), 100.0 * p.max_move_rel(),
                                   p.min_distortion(), p.mean_distortion(), p.elapsed_s());
    } else {
      std::cerr << absl::StrFormat(
          "progress stage=%s iteration=%d active_curves=%d active_faces=%d failing=%d "
          "max_move_rel=%.6g min_distortion=%.6g mean_distortion=%.6g elapsed_s=%.3f\n",
          p.stage(), p.iteration(), p.active_curves(), p.active_faces(), p.failing(),
          p.max_move_rel(), p.min_distortion(), p.mean_distortion(), p.elapsed_s());
    }
  }

 private:
  bool quiet_, tty_, header_ = false;
};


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
    if (name == "length") p->set_length(w);
    else if (name == "area") p->set_area(w);
    else if (name == "orthogonality") p->set_orthogonality(w);
    else if (name == "winslow") p->set_winslow(w);
    else if (name == "area_orthogonality") p->set_area_orthogonality(w);
    else
      return absl::InvalidArgumentError(absl::StrCat(
          "--principle: unknown principle '", name,
          "' (length, area, orthogonality, winslow, area_orthogonality)"));
  }
  return absl::OkStatus();
}

// What the global stage held back or undid, on stderr: failed faces always (they kept their
// positions), held fan apexes unless quiet.
void PrintGlobalDiagnostics(const v1::GlobalDiagnostics& d, bool quiet) {
  if (d.face_errors() > 0) {
    std::cerr << "shellsmooth: warning: " << d.face_errors()
              << " face(s) could not be smoothed and keep their positions; first: "
              << d.first_face_error() << "\n";
  }
  if (!quiet && d.held_face_nodes() > 0) {
    std::cerr << d.held_face_nodes()
              << " face node(s) with more elements than --max-face-valence (fan apexes) held\n";
  }
}

// What the local stage left, on stderr unless quiet: how many elements still fail the target,
// and the tags of the first of those no node move can fix (they need remeshing).
void PrintLocalDiagnostics(const v1::LocalDiagnostics& d, bool quiet) {
  if (quiet || d.failing_elements_size() == 0) return;
  std::cerr << d.failing_elements_size() << " element(s) still fail the local target";
  if (d.locked_elements_size() > 0) {
    std::cerr << "; " << d.locked_elements_size()
              << " of them pass at no position of their nodes (the other corners on B-rep "
                 "vertices): remesh there, e.g. element(s)";
    for (int i = 0; i < std::min(d.locked_elements_size(), 10); ++i) {
      std::cerr << " " << d.locked_elements(i);
    }
    if (d.locked_elements_size() > 10) std::cerr << " …";
  }
  std::cerr << " (all listed in the report's local_diagnostics)\n";
}

// --report-html: the report as one HTML page (client/html_report.h), written atomically.
absl::Status WriteHtmlReport(const SmoothCommandOptions& o, const v1::SmoothingReport& report) {
  if (o.report_html.empty()) return absl::OkStatus();
  HtmlReportContext context;
  context.title = o.mesh;
  context.inputs = {{"geometry", o.geometry}, {"mesh", o.mesh}, {"output", o.output}};
  if (!o.server.empty()) context.inputs.emplace_back("server", o.server);
  const std::string html = SmoothingReportHtml(report, context);
  return WriteFileAtomically(o.report_html, [&](std::ostream& out) {
    out << html;
    return absl::OkStatus();
  });
}

// --server: the same options over gRPC; the server returns the report and the result in the
// format of the output's extension.
int RunSmoothRemote(const SmoothCommandOptions& o, const v1::SmoothOptions& wire_options,
                    ProgressPrinter& printer) {
  remote::RemoteOptions remote_options;
  remote_options.server = o.server;
  remote_options.ca_cert = o.ca_cert;
  remote_options.client_cert = o.client_cert;
  remote_options.client_key = o.client_key;
  if (!o.token_file.empty()) {
    std::ifstream in(o.token_file);
    if (!in) {
      return ReportError(absl::InvalidArgumentError(
          absl::StrCat(o.token_file, ": cannot read the token file")));
    }
    std::getline(in, remote_options.token);
  }
  auto format = remote::FileFormatFromPath(o.output);
  if (!format.ok()) return ReportError(format.status());
  auto outcome = remote::SmoothRemote(remote_options, o.geometry, o.mesh, wire_options, *format,
                                      [&printer](const v1::Progress& p) { printer.Print(p); });
  if (!outcome.ok()) return ReportError(outcome.status());
  if (absl::Status s = WriteFileAtomically(o.output, [&](std::ostream& out) {
        out.write(outcome->result.data(), static_cast<std::streamsize>(outcome->result.size()));
        return absl::OkStatus();
      });
      !s.ok()) {
    return ReportError(s);
  }
  if (!o.report.empty()) {
    auto json = ToJson(outcome->report, /*pretty=*/true);
    if (!json.ok()) return ReportError(json.status());
    if (absl::Status s = WriteFileAtomically(o.report, [&](std::ostream& out) {
          out << *json << "\n";
          return absl::OkStatus();
        });
        !s.ok()) {
      return ReportError(s);
    }
  }
  if (absl::Status s = WriteHtmlReport(o, outcome->report); !s.ok()) return ReportError(s);
  if (!o.quiet) {
    const v1::Timings& t = outcome->report.timings();
    std::cerr << absl::StrFormat(
        "\nwrote %s (job %s on %s) — %s; t_init %.3f s, t_total %.3f s\n", o.output,
        outcome->job_name, o.server, outcome->report.stop_reason(), t.t_init(), t.t_total());
  }
  PrintGlobalDiagnostics(outcome->report.global_diagnostics(), o.quiet);
  PrintLocalDiagnostics(outcome->report.local_diagnostics(), o.quiet);
  if (outcome->report.after().has_inverted() && outcome->report.after().inverted() > 0) {
    return ReportError(absl::InternalError(absl::StrCat(
        outcome->report.after().inverted(), " elements are inverted after smoothing")));
  }
  return kExitOk;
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
    return absl::InvalidArgumentError(absl::StrCat(flag, " '", text, "': unknown metric '",
                                                   b.metric(), "'"));
  }
  return b;
}

absl::StatusOr<v1::SmoothOptions> BuildSmoothOptions(const SmoothCommandOptions& o) {
  v1::SmoothOptions out;
  if (o.stage == "global") out.set_stage(v1::STAGE_GLOBAL);
  else if (o.stage == "local") out.set_stage(v1::STAGE_LOCAL);
  else if (o.stage == "both") out.set_stage(v1::STAGE_BOTH);
  else return absl::InvalidArgumentError("--stage must be global, local or both");
  if (o.scheme == "local") out.set_scheme(v1::SCHEME_LOCAL);
  else if (o.scheme == "global") out.set_scheme(v1::SCHEME_GLOBAL);
  else return absl::InvalidArgumentError("--scheme must be local or global");
  if (o.edge_weights == "capped") out.set_edge_weights(v1::EDGE_WEIGHTS_CAPPED);
  else if (o.edge_weights == "uniform") out.set_edge_weights(v1::EDGE_WEIGHTS_UNIFORM);
  else if (o.edge_weights == "paper") out.set_edge_weights(v1::EDGE_WEIGHTS_INVERSE_SQUARE);
  else return absl::InvalidArgumentError("--edge-weights must be capped, uniform or paper");
  if (!o.principle.empty()) {
    if (absl::Status s = ApplyPrinciple(o.principle, out.mutable_principle()); !s.ok()) return s;
  }
  out.set_iterations(o.iterations);
  out.set_layers(o.layers);
  out.set_distance(o.distance);
  out.set_no_lift(o.no_lift);
  if (o.convergence) {
    if (!(*o.convergence > 0.0 && *o.convergence < 1.0)) {
      return absl::InvalidArgumentError("--convergence must be in (0, 1)");
    }
    out.set_convergence(*o.convergence);
  }
  if (o.theta_max) {
    if (!(*o.theta_max > 0.0 && *o.theta_max <= 180.0)) {
      return absl::InvalidArgumentError("--theta-max must be in (0, 180] degrees");
    }
    out.set_theta_max_deg(*o.theta_max);
  }
  if (o.min_edge_ratio) {
    if (!(*o.min_edge_ratio >= 0.0 && *o.min_edge_ratio < 1.0)) {
      return absl::InvalidArgumentError("--min-edge-ratio must be in [0, 1)");
    }
    out.set_min_edge_ratio(*o.min_edge_ratio);
  }
  out.set_constraints_never_worse(o.constraints_never_worse);
  if (o.max_face_valence) {
    if (*o.max_face_valence < 0) {
      return absl::InvalidArgumentError("--max-face-valence must be >= 0 (0 = no limit)");
    }
    out.set_max_face_node_valence(*o.max_face_valence);
  }
  out.set_local_iterations(o.local_iterations);
  if (!o.target.empty()) {
    auto t = ParseMetricBound(o.target, "--target");
    if (!t.ok()) return t.status();
    *out.mutable_target() = *t;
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
  // Validate everything the core would reject, now (exit code 2 for bad flags).
  auto core = FromProto(out);
  if (!core.ok()) return core.status();
  return out;
}

int RunSmooth(const SmoothCommandOptions& o) {
  auto wire_options = BuildSmoothOptions(o);
  if (!wire_options.ok()) {
    ReportError(wire_options.status());
    return kExitUsage;
  }
  if (auto format = MeshFileFormatFromPath(o.output); !format.ok()) {
    ReportError(format.status());
    return kExitUsage;
  }
  ProgressPrinter printer(o.quiet);
  if (!o.server.empty()) return RunSmoothRemote(o, *wire_options, printer);

  const auto start = std::chrono::steady_clock::now();
  auto brep = ReadGeometryFile(o.geometry);
  if (!brep.ok()) return ReportError(brep.status());
  auto mesh = ReadMeshFile(o.mesh);
  if (!mesh.ok()) return ReportError(mesh.status());
  auto geometry = PrepareGeometry(std::move(*brep));
  if (!geometry.ok()) return ReportError(geometry.status());
  const double t_init =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  auto options = FromProto(*wire_options);
  if (!options.ok()) return ReportError(options.status());
  auto result = SmoothMesh(
      *mesh, *geometry, *options,
      [&printer](const ProgressEvent& e) {
        v1::Progress p;
        ToProto(e, &p);
        printer.Print(p);
      },
      nullptr, t_init);
  if (!result.ok()) return ReportError(result.status());

  WriteMeshOptions write;
  write.geometry = &(*geometry)->brep;
  write.thresholds = options->thresholds;
  if (absl::Status s = WriteMeshFile(result->mesh, o.output, write); !s.ok()) {
    return ReportError(s);
  }
  v1::SmoothingReport report;
  ToProto(*result, *options, &report);
  if (!o.report.empty()) {
    auto json = ToJson(report, /*pretty=*/true);
    if (!json.ok()) return ReportError(json.status());
    if (absl::Status s = WriteFileAtomically(o.report, [&](std::ostream& out) {
          out << *json << "\n";
          return absl::OkStatus();
        }); !s.ok()) {
      return ReportError(s);
    }
  }
  if (absl::Status s = WriteHtmlReport(o, report); !s.ok()) return ReportError(s);
  if (!o.quiet) {
    if (result->projection) {
      const ProjectionClassification& p = *result->projection;
      std::cerr << absl::StrFormat(
          "\n%s has no classification: classified by projection on the geometry (%d vertex, "
          "%d curve, %d face nodes; largest distance %.3g)\n",
          o.mesh, p.vertex_nodes, p.curve_nodes, p.face_nodes, p.max_distance);
    }
    std::cerr << "\nbefore:\n";
    PrintQualityTable(result->before, std::cerr);
    std::cerr << "\nafter:\n";
    PrintQualityTable(result->after, std::cerr);
    std::cerr << absl::StrFormat(
        "\nwrote %s — %s; t_init %.3f s, t_edge %.3f s, t_face %.3f s, t_proj %.3f s, "
        "t_local %.3f s, t_total %.3f s\n",
        o.output, result->stop_reason.empty() ? result->local_stop_reason : result->stop_reason,
        result->timings.t_init, result->timings.t_edge, result->timings.t_face,
        result->timings.t_proj, result->timings.t_local, result->timings.t_total);
  }
  PrintGlobalDiagnostics(report.global_diagnostics(), o.quiet);
  PrintLocalDiagnostics(report.local_diagnostics(), o.quiet);
  if (result->after.inverted.value_or(0) > 0) {
    return ReportError(absl::InternalError(
        absl::StrCat(*result->after.inverted, " elements are inverted after smoothing")));
  }
  if (o.require_target && options->stage != SmoothStage::kGlobal) {
    const auto& metrics = result->after.metrics;
    for (const quality::MetricSummary& m : metrics) {
      if (m.metric == options->local.target.metric && m.failing > 0) {
        std::cerr << "shellsmooth: " << m.failing << " elements still fail the target\n";
        return kExitGuarantee;
      }
    }
  }
  return kExitOk;
}

void AddSmoothCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<SmoothCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "smooth", "Smooth a shell mesh on its faceted B-rep geometry (paper §4 and §5)");
  cmd->add_option("--geometry", o->geometry, "Faceted B-rep (.msh)")->required();
  cmd->add_option("--mesh", o->mesh, "Shell mesh (.msh or Nastran)")->required();
  cmd->add_option("-o,--output", o->output, "Smoothed mesh (.msh, .bdf/.nas, .vtu)")->required();
  cmd->add_option("--report", o->report, "Write the smoothing report (JSON)");
  cmd->add_option("--report-html", o->report_html,
                  "Write the smoothing report as a self-contained HTML page (histograms, "
                  "convergence, timings, options, elements still failing)");
  cmd->add_option("--stage", o->stage, "global | local | both")->capture_default_str();
  cmd->add_option("--scheme", o->scheme, "local (Gauss–Seidel) | global (sparse system)")
      ->capture_default_str();
  cmd->add_option("--edge-weights", o->edge_weights,
                  "Edge-stage Laplacian weights: capped (1, falling as 1/l^2 beyond sqrt(2) x "
                  "the curve spacing) | uniform (1) | paper (1/l^2)")
      ->capture_default_str();
  cmd->add_option("--principle", o->principle,
                  "Face principle weights, e.g. length=1,area=0.01,orthogonality=0.01 | winslow");
  cmd->add_option("--iterations", o->iterations, "Global iterations (default 10)");
  auto* layers = cmd->add_option("--layers", o->layers,
                                 "Smooth only face nodes within K element layers of the edges");
  cmd->add_option("--distance", o->distance,
                  "Smooth only face nodes within this distance of the edges (model units)")
      ->excludes(layers);
  cmd->add_flag("--no-lift", o->no_lift, "Keep edge nodes on the polylines (no Hermite lift)");
  cmd->add_option("--convergence", o->convergence,
                  "Global: a curve / face converges when its largest move is below this fraction "
                  "of the local element size (default 0.04)");
  cmd->add_option("--theta-max", o->theta_max,
                  "Global: edge nodes whose angle prev-node-next is below this stay fixed "
                  "(degrees, default 80)");
  cmd->add_option("--min-edge-ratio", o->min_edge_ratio,
                  "Global and local: no element's shortest edge below this fraction of its input "
                  "length (default 0.1, 0 = off; e.g. 0.3 for explicit crash time steps)");
  cmd->add_option("--max-face-valence", o->max_face_valence,
                  "Global: face nodes with more elements than this (fan apexes) stay put "
                  "(default 12, 0 = no limit)");
  cmd->add_option("--target", o->target, "Local stage target, e.g. \"taper<0.5\"");
  cmd->add_flag("--constraints-never-worse", o->constraints_never_worse,
                "Local: no move may make an element worse in a constraint it already fails "
                "(default: only the constraints that held are protected)");
  cmd->add_option("--constraint", o->constraints,
                  "Local stage constraint, e.g. \"min_angle>30\"; repeatable");
  cmd->add_option("--local-iterations", o->local_iterations, "Local iterations (default 12)");
  cmd->add_option("--threshold", o->thresholds, "Report threshold NAME=VALUE; repeatable");
  cmd->add_flag("--require-target", o->require_target,
                "Exit 4 when elements still fail the local target");
  cmd->add_option("--server", o->server, "Smooth on a shellsmooth-server at HOST:PORT");
  cmd->add_option("--token-file", o->token_file, "Remote: file holding the bearer token");
  cmd->add_option("--ca-cert", o->ca_cert, "Remote: TLS root certificate (PEM)");
  cmd->add_option("--client-cert", o->client_cert, "Remote: mutual TLS client certificate");
  cmd->add_option("--client-key", o->client_key, "Remote: mutual TLS client key");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress or summary on stderr");
  cmd->callback([o, exit_code] { *exit_code = RunSmooth(*o); });
}

}  // namespace shellsmooth::cli
