#include "client/quality_command.h"

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "absl/strings/str_format.h"
#include "client/cli_common.h"
#include "client/report_table.h"
#include "core/io/mesh_files.h"
#include "proto/convert/json.h"
#include "proto/convert/quality_convert.h"

namespace shellsmooth::cli {

void AddQualityCommand(CLI::App& app, int* exit_code) {
  auto options = std::make_shared<QualityCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "quality", "Print the quality report of a shell mesh (.msh or Nastran .bdf/.nas)");
  cmd->add_option("MESH", options->mesh_path, "Shell mesh file")->required();
  cmd->add_option("--geometry", options->geometry_path,
                  "Faceted B-rep (.msh): reference normals from its facets, count inverted "
                  "elements");
  cmd->add_flag("--json", options->json,
                "Print the report as one JSON object (schema: docs/report.md) on stdout");
  cmd->add_option("--threshold", options->thresholds,
                  "Override a threshold, NAME=VALUE (e.g. taper=0.4); repeatable");
  cmd->add_option("--bins", options->bins, "Histogram bins")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->callback([options, exit_code] { *exit_code = RunQuality(*options); });
}

int RunQuality(const QualityCommandOptions& options) {
  quality::Thresholds thresholds;
  for (const std::string& spec : options.thresholds) {
    if (absl::Status s = ApplyThreshold(spec, &thresholds); !s.ok()) {
      ReportError(s);
      return kExitUsage;
    }
  }
  auto mesh = ReadMeshFile(options.mesh_path);
  if (!mesh.ok()) return ReportError(mesh.status());
  std::optional<Brep> geometry;
  if (!options.geometry_path.empty()) {
    auto brep = ReadGeometryFile(options.geometry_path);
    if (!brep.ok()) return ReportError(brep.status());
    geometry = std::move(*brep);
  }
  auto evaluated = quality::EvaluateMesh(*mesh, geometry ? &*geometry : nullptr, thresholds,
                                         options.bins);
  if (!evaluated.ok()) return ReportError(evaluated.status());

  if (options.json) {
    v1::QualityReport report;
    ToProto(evaluated->report, &report);
    auto json = ToJson(report, /*pretty=*/false);
    if (!json.ok()) return ReportError(json.status());
    std::cout << *json << "\n";
  } else {
    std::cout << "mesh: " << options.mesh_path << "\n";
    if (!options.geometry_path.empty()) std::cout << "geometry: " << options.geometry_path << "\n";
    PrintQualityTable(evaluated->report, std::cout);
  }
  return kExitOk;
}

}  // namespace shellsmooth::cli
