#include "client/inspect_command.h"

#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "absl/strings/str_format.h"
#include "client/cli_common.h"
#include "core/brep/feature_curves.h"
#include "core/common/stopwatch.h"
#include "core/geometry/classify_by_projection.h"
#include "core/geometry/mesh_binding.h"
#include "core/geometry/prepared_geometry.h"
#include "core/io/mesh_files.h"
#include "proto/convert/json.h"
#include "shellsmooth/v1/inspect.pb.h"

namespace shellsmooth::cli {
namespace {

struct InspectOptions {
  std::string geometry, mesh;
  bool json = false;
  double feature_angle_deg = 30.0;
};


int RunInspect(const InspectOptions& options) {
  auto brep = ReadGeometryFile(options.geometry);
  if (!brep.ok()) return ReportError(brep.status());
  auto mesh = ReadMeshFile(options.mesh);
  if (!mesh.ok()) return ReportError(mesh.status());

  v1::InspectReport r;
  r.set_faces(static_cast<int32_t>(brep->faces.size()));
  r.set_curves(static_cast<int32_t>(brep->curves.size()));
  r.set_vertices(static_cast<int32_t>(brep->vertices.size()));
  for (const BrepCurve& c : brep->curves) {
    switch (c.kind) {
      case CurveKind::kSeam: r.set_seam_curves(r.seam_curves() + 1); break;
      case CurveKind::kFree: r.set_free_curves(r.free_curves() + 1); break;
      case CurveKind::kNonManifold: r.set_non_manifold_curves(r.non_manifold_curves() + 1); break;
      case CurveKind::kManifold: r.set_manifold_curves(r.manifold_curves() + 1); break;
      case CurveKind::kDegenerate: r.set_degenerate_curves(r.degenerate_curves() + 1); break;
      case CurveKind::kUnused: break;
    }
  }

  if (!(options.feature_angle_deg > 0.0 && options.feature_angle_deg < 180.0)) {
    return ReportError(absl::InvalidArgumentError(absl::StrFormat(
        "--feature-angle %g: must be in (0, 180) degrees", options.feature_angle_deg)));
  }
  const FeatureClassification features = ClassifyFeatureCurves(*brep, options.feature_angle_deg);
  r.set_feature_angle_deg(options.feature_angle_deg);
  r.set_non_feature_curves(features.non_feature_curves);
  r.set_non_feature_vertices(features.non_feature_vertices);

  const Stopwatch start;
  auto prepared = PrepareGeometry(std::move(*brep));
  if (!prepared.ok()) return ReportError(prepared.status());
  const Stopwatch locate_start;
  std::optional<ProjectionClassification> projection;
  if (IsUnclassified(*mesh)) {  // Nastran: classify by projection first
    auto p = ClassifyByProjection(*mesh, **prepared);
    if (!p.ok()) return ReportError(p.status());
    projection = *p;
  }
  auto binding = MeshBinding::Bind(*mesh, *prepared);
  if (!binding.ok()) return ReportError(binding.status());
  r.set_t_locate_s(locate_start.Seconds());
  r.set_t_init_s(start.Seconds());
  r.set_t_index_s((*prepared)->timings.t_index);
  r.set_t_param_s((*prepared)->timings.t_param);

  double distortion_area = 0.0, area = 0.0;
  for (const auto& param : (*prepared)->params) {
    if (!param) continue;
    r.set_seams_cut(r.seams_cut() + param->num_seams);
    if (param->num_holes > 0) r.set_faces_with_holes(r.faces_with_holes() + 1);
    if (param->quality.bijective) r.set_faces_bijective(r.faces_bijective() + 1);
    if (param->quality.max_distortion > r.max_param_distortion()) {
      r.set_max_param_distortion(param->quality.max_distortion);
      r.set_worst_distortion_face(param->face_tag);
    }
    distortion_area += param->quality.mean_distortion * param->quality.xyz_area;
    area += param->quality.xyz_area;
  }
  r.set_mean_param_distortion(area > 0 ? distortion_area / area : 0.0);
  for (const NodeLocation& at : binding->locations()) {
    const auto e = static_cast<size_t>(at.entity);
    if (at.dim == EntityDim::kCurve && !features.curves[e].feature) {
      r.set_nodes_on_non_feature_curves(r.nodes_on_non_feature_curves() + 1);
    } else if (at.dim == EntityDim::kVertex && !features.vertex_feature[e]) {
      r.set_nodes_on_non_feature_vertices(r.nodes_on_non_feature_vertices() + 1);
    }
  }
  const NodeDistanceSummary d = binding->distance_summary();
  r.set_max_node_distance_rel(d.max_distance_rel);
  r.set_worst_node(d.worst_node_tag);
  r.set_mesh_nodes(mesh->NumNodes());
  r.set_mesh_elements(mesh->NumElements());

  if (options.json) {
    auto json = ToJson(r, /*pretty=*/false);
    if (!json.ok()) return ReportError(json.status());
    std::cout << *json << "\n";
    return kExitOk;
  }
  std::cout << absl::StrFormat(
      "geometry: %s\nmesh:     %s (%d nodes, %d elements)\n\n"
      "faces %d (bijective %d, with holes %d), curves %d (free %d, manifold %d, seam %d, "
      "non-manifold %d, degenerate %d), vertices %d, seams cut %d\n"
      "parametrisation distortion: max %.4g (face %d), area-weighted mean %.4g\n"
      "node distance to entity: max %.3g of the model diagonal (node %d)\n"
      "feature angle %g deg: %d non-feature curves (%d mesh nodes), %d non-feature vertices "
      "(%d mesh nodes)\n"
      "init: %.3f s (indexes %.3f s, parametrisation %.3f s, node location %.3f s)\n",
      options.geometry, options.mesh, r.mesh_nodes(), r.mesh_elements(), r.faces(),
      r.faces_bijective(), r.faces_with_holes(), r.curves(), r.free_curves(),
      r.manifold_curves(), r.seam_curves(), r.non_manifold_curves(), r.degenerate_curves(),
      r.vertices(), r.seams_cut(), r.max_param_distortion(), r.worst_distortion_face(),
      r.mean_param_distortion(), r.max_node_distance_rel(), r.worst_node(),
      r.feature_angle_deg(), r.non_feature_curves(), r.nodes_on_non_feature_curves(),
      r.non_feature_vertices(), r.nodes_on_non_feature_vertices(), r.t_init_s(),
      r.t_index_s(), r.t_param_s(), r.t_locate_s());
  if (projection) {
    std::cout << absl::StrFormat(
        "classified by projection (the mesh has no classification): %d vertex, %d curve, %d "
        "face nodes, largest distance %.3g\n",
        projection->vertex_nodes, projection->curve_nodes, projection->face_nodes,
        projection->max_distance);
  }
  return kExitOk;
}

}  // namespace

void AddInspectCommand(CLI::App& app, int* exit_code) {
  auto options = std::make_shared<InspectOptions>();
  CLI::App* cmd = app.add_subcommand(
      "inspect", "Initialise a geometry (parametrisation, indexes) and locate a mesh on it");
  cmd->add_option("--geometry", options->geometry, "Faceted B-rep (.msh)")->required();
  cmd->add_option("--mesh", options->mesh, "Shell mesh (.msh or Nastran)")->required();
  cmd->add_flag("--json", options->json, "Print one JSON object (schema: docs/report.md)");
  cmd->add_option("--feature-angle", options->feature_angle_deg,
                  "Count the curves whose two faces meet below this angle (degrees, default 30) "
                  "as non-features");
  cmd->callback([options, exit_code] { *exit_code = RunInspect(*options); });
}

}  // namespace shellsmooth::cli
