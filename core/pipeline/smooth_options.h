// The options of one smoothing job: which stages run, each stage's options (with their stage:
// core/smooth/global_options.h, core/optimise/local_options.h), the shortest-edge floor both
// stages share, and the report thresholds. ValidateSmoothOptions is the one validation the CLI,
// the gRPC service (proto/convert) and the C++ API apply.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "core/optimise/local_options.h"
#include "core/quality/edge_floor.h"
#include "core/quality/quality_report.h"
#include "core/spatial/node_location.h"
#include "core/smooth/global_options.h"

namespace shellsmooth {

// Largest accepted SmoothOptions::max_move (× the local element size): beyond a few element
// sizes the limit no longer binds.
inline constexpr double kMaxMoveFactor = 1000.0;

enum class SmoothStage { kGlobal, kLocal, kBoth };

struct SmoothOptions {
  SmoothStage stage = SmoothStage::kGlobal;
  GlobalSmoothOptions global;
  LocalSmoothOptions local;
  // The shortest-edge floor of both stages (core/quality/edge_floor.h: in [0, 1), 0 = off):
  // no element's shortest edge below this fraction of its input shortest edge. SmoothMesh
  // passes it to each stage (GlobalStageOptions, LocalStageOptions); global.min_edge_ratio and
  // local.min_edge_ratio, the stages' own copies for direct calls of the stage drivers, must
  // keep their default here (ValidateSmoothOptions refuses a SmoothOptions that sets them).
  double min_edge_ratio = kDefaultMinEdgeRatio;
  // Nodes neither stage moves (indices into ShellMesh::xyz, any order, duplicates allowed):
  // on output they are bit-identical to the input. Empty = only the vertex nodes stay (as
  // always). SmoothMesh hands them to each stage (GlobalStageOptions, LocalStageOptions);
  // global.fixed_nodes and local.fixed_nodes must stay empty here.
  std::vector<int32_t> fixed_nodes;
  // How far a node may lie from its geometry entity when the mesh is classified by projection
  // and bound (core/spatial/node_location.h). A geometry tessellated from CAD (core/cad) needs
  // diagonal_floor >= a few chordal deflections / the model diagonal: a mesh made on the exact
  // CAD lies up to the deflection off the facets.
  LocateOptions locate;
  // The move limit of both stages (core/geometry/move_limit.h; docs/algorithms.md "Move
  // limit"): no node ends farther than max_move × its local element size from its input
  // position — the mean length of the input's element edges at the node, model units; along
  // the curve for a curve node, straight in 3D for a face node. 0 = off (the default); else
  // finite and in (0, kMaxMoveFactor]. SmoothMesh builds the limit from the input and hands it
  // to each stage (GlobalSmoothOptions::move_limit, LocalSmoothOptions::move_limit), which must
  // stay null here.
  double max_move = 0.0;
  quality::Thresholds thresholds;  // for the before/after quality reports
};

// OK when the stage options (ValidateGlobalSmoothOptions, ValidateLocalSmoothOptions) and
// min_edge_ratio and max_move are in range, fixed_nodes holds no negative index, locate's
// tolerances are finite with relative_tolerance > 0 and diagonal_floor in [0, 1), and the stages'
// own min_edge_ratio, fixed_nodes and move_limit copies are untouched; else InvalidArgument naming
// the field and its value.
absl::Status ValidateSmoothOptions(const SmoothOptions& options);

// The options each stage runs with: `options.global` / `options.local` with min_edge_ratio
// and fixed_nodes taken from `options`.
GlobalSmoothOptions GlobalStageOptions(const SmoothOptions& options);
LocalSmoothOptions LocalStageOptions(const SmoothOptions& options);

}  // namespace shellsmooth
