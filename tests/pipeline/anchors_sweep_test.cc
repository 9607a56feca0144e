// Anchors and selections on every bundled case and the stages global and both, through the
// functions `shellsmooth smooth` runs them with (client/smooth_deck.h, core/selection/named_sets.h,
// core/selection/element_selection.h) and RunSmoothingJob (each run also once without the anchors,
// by SmoothMesh):
//   --fix-nodes     every 7th node off the B-rep vertices and every 3rd curve node, listed in an
//                   id file;
//   --fix-set       an MSH physical group added to the case's mesh file (the face of most failing
//                   elements among those holding at most half the mesh, "Flange", and the curve of
//                   most nodes outside it, "Edge"), read back with ReadInputSets;
//   --select        elements=FILE with every element of half the B-rep faces, elements=FILE with
//                   the failing elements and the elements sharing a node with them, set= with a
//                   surface physical group on the other half, and pid= on the case written as a
//                   Nastran deck (PID = face tag) with half its PIDs and SPC1 on nodes inside.
// Each run: every held node bit-identical, and most of them move in the same run without the
// anchors (so the check can fail); other nodes move; nothing inverted; the extremes no worse;
// nodes on their entities, vertex nodes unmoved; the report's fixed_nodes (total and by_reason)
// count exactly the held nodes; in stage both no more elements failing the local target, in the
// whole mesh and in a selection.
// Built twice: SHELLSMOOTH_SLOW_CASES selects only the large case (ctest label "slow").
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "client/smooth_deck.h"
#include "core/geometry/classify_by_projection.h"
#include "core/geometry/mesh_binding.h"
#include "core/io/mesh_files.h"
#include "core/io/msh_reader.h"
#include "core/io/msh_writer.h"
#include "core/io/nastran_writer.h"
#include "core/optimise/local_smoother.h"
#include "core/pipeline/smooth_mesh.h"
#include "core/pipeline/smoothing_job.h"
#include "core/quality/metrics.h"
#include "core/quality/quality_floors.h"
#include "core/quality/reference_normals.h"
#include "core/selection/element_selection.h"
#include "core/selection/named_sets.h"
#include "gtest/gtest.h"
#include "proto/convert/smoothing_convert.h"
#include "shellsmooth/v1/smoothing.pb.h"
#include "tests/common/case_loading.h"
#include "tests/common/pipeline_checks.h"
#include "tests/common/test_data.h"
#include "tests/common/test_files.h"

namespace shellsmooth {
namespace {
namespace fs = std::filesystem;

constexpr const char* kLargeCase = "casting_ribs_large";
constexpr int kFlangeTag = 9001;  // physical group tags added to the case's mesh file
constexpr int kEdgeTag = 9002;
constexpr int kHalfTag = 9003;

using Param = std::tuple<std::string, SmoothStage>;

using testing::StageName;

bool SameBits(const Vec3& a, const Vec3& b) {
  return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0;
}

const quality::MetricSummary& Summary(const quality::QualityReport& r, quality::Metric m) {
  return r.metrics[static_cast<size_t>(m)];
}

// Elements of `mesh` failing the local target, as flags.
std::vector<bool> FailingFlags(const ShellMesh& mesh, const Brep& brep, const MetricBound& target) {
  auto normals = quality::ComputeReferenceNormals(mesh, brep);
  EXPECT_TRUE(normals.ok()) << normals.status();
  std::vector<bool> flags(static_cast<size_t>(mesh.NumElements()), false);
  if (!normals.ok()) return flags;
  for (int32_t e : FailingElements(mesh, target, *normals)) flags[e] = true;
  return flags;
}

// Face tags of the elements, distinct and ascending.
std::vector<int> ElementFaces(const ShellMesh& mesh) {
  std::vector<int> faces(mesh.element_face.begin(), mesh.element_face.end());
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  return faces;
}

// The mesh nodes a surface (dim 2) or curve (dim 1) physical group on entity `tag` holds by
// MshSets' contract, computed here from the ShellMesh: the nodes of its elements (or lines) and
// the nodes classified on it, its bounding curves and their points.
std::set<int32_t> GroupNodes(const ShellMesh& mesh, EntityDim dim, int tag) {
  const Topology& topo = mesh.topology;
  std::set<std::pair<EntityDim, int>> closure = {{dim, tag}};
  std::vector<int> curves;
  if (dim == EntityDim::kFace) {
    const int s = topo.SurfaceIndex(tag);
    if (s >= 0) {
      for (int c : topo.surfaces[s].bounding_curves) curves.push_back(std::abs(c));
    }
  } else {
    curves.push_back(tag);
  }
  for (int c : curves) {
    closure.insert({EntityDim::kCurve, c});
    const int ci = topo.CurveIndex(c);
    if (ci < 0) continue;
    for (int p : topo.curves[ci].bounding_points) closure.insert({EntityDim::kVertex, std::abs(p)});
  }
  std::set<int32_t> nodes;
  for (int32_t v = 0; v < mesh.NumNodes(); ++v) {
    if (closure.count({mesh.classification[v].dim, mesh.classification[v].tag}) != 0) {
      nodes.insert(v);
    }
  }
  if (dim == EntityDim::kFace) {
    for (int32_t e = 0; e < mesh.NumElements(); ++e) {
      if (mesh.element_face[e] != tag) continue;
      for (int k = 0; k < mesh.NumCorners(e); ++k) nodes.insert(mesh.element_nodes[e][k]);
    }
  } else {
    for (const MeshLine& line : mesh.lines) {
      if (line.curve_tag == tag) nodes.insert(line.nodes.begin(), line.nodes.end());
    }
  }
  return nodes;
}

// The nodes of the elements not flagged in `selected` (what --select must hold).
std::set<int32_t> NodesOutside(const ShellMesh& mesh, const std::vector<bool>& selected) {
  std::set<int32_t> nodes;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    if (selected[e]) continue;
    for (int k = 0; k < mesh.NumCorners(e); ++k) nodes.insert(mesh.element_nodes[e][k]);
  }
  return nodes;
}

class AnchorsCase : public ::testing::TestWithParam<Param> {
 protected:
  void SetUp() override {
    const auto& [name, stage] = GetParam();
    name_ = name;
    stage_ = stage;
    auto loaded = testing::LoadCase(testing::CaseDir(name_));
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    loaded_ = *std::move(loaded);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string test = std::string(info->test_suite_name()) + "_" + info->name();
    std::replace(test.begin(), test.end(), '/', '_');
    scratch_ = fs::temp_directory_path() /
               ("shellsmooth_anchors_" + std::to_string(::getpid()) + "_" + test);
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
    options_.stage = stage_;
  }
  void TearDown() override { fs::remove_all(scratch_); }

  const Brep& brep() const { return loaded_.geometry->brep; }

  // Smooths `in` with `fixed` held, and once without, and checks what every anchor promises:
  // held nodes bit-identical (and most of them moving without the anchors), other nodes moving,
  // nothing inverted, extremes no worse, nodes on their entities, the report counting `reasons`.
  // `label` names the run in messages. Returns the anchored run's result.
  SmoothResult RunAnchored(const std::string& label, const ShellMesh& in, const FixedNodeSet& fixed,
                           const std::map<std::string, int64_t>& reasons) {
    SCOPED_TRACE(label);
    SmoothOptions options = options_;
    options.fixed_nodes = fixed.nodes;
    auto free_run = SmoothMesh(in, loaded_.geometry, options_);
    EXPECT_TRUE(free_run.ok()) << free_run.status();
    // The anchored run as `smooth` runs a job (RunSmoothingJob on the prepared geometry).
    SmoothingJobInput input;
    input.mesh = in;
    input.prepared = loaded_.geometry;
    auto job = RunSmoothingJob(std::move(input), options);
    EXPECT_TRUE(job.ok()) << job.status();
    if (!free_run.ok() || !job.ok()) return {};
    EXPECT_FALSE(job->prepared_here);
    SmoothResult* run = &job->result;
    const ShellMesh& out = run->mesh;
    EXPECT_EQ(out.NumNodes(), in.NumNodes());

    // Held nodes bit-identical; most of them move when free.
    std::vector<bool> held(static_cast<size_t>(in.NumNodes()), false);
    int moved_held = 0, moved_when_free = 0, moved_other = 0;
    for (int32_t v : fixed.nodes) {
      held[v] = true;
      moved_when_free += !SameBits(free_run->mesh.xyz[v], in.xyz[v]);
      if (!SameBits(out.xyz[v], in.xyz[v])) {
        if (++moved_held <= 10) {
          ADD_FAILURE() << "held node " << in.node_tags[v] << " moved from (" << in.xyz[v].x()
                        << ", " << in.xyz[v].y() << ", " << in.xyz[v].z() << ") by "
                        << (out.xyz[v] - in.xyz[v]).norm();
        }
      }
    }
    for (int32_t v = 0; v < in.NumNodes(); ++v) {
      moved_other += !held[v] && !SameBits(out.xyz[v], in.xyz[v]);
    }
    EXPECT_EQ(moved_held, 0) << "held nodes that moved";
    EXPECT_GT(2 * moved_when_free, static_cast<int>(fixed.nodes.size()))
        << "fewer than half the held nodes move without the anchors: the check proves little";
    EXPECT_GT(moved_other, 0) << "the anchors froze the whole mesh";

    // Nothing inverted; extremes no worse.
    EXPECT_EQ(run->before.inverted.value_or(-1), 0);
    EXPECT_EQ(run->after.inverted.value_or(-1), 0);
    // Mean distortion of the elements touching no held node ([0]) and of those touching one
    // ([1]), input and output.
    double free_mean[2] = {0.0, 0.0}, held_mean[2] = {0.0, 0.0};
    int n_free = 0, n_touching = 0;
    auto normals_in = quality::ComputeReferenceNormals(in, brep());
    auto normals_out = quality::ComputeReferenceNormals(out, brep());
    EXPECT_TRUE(normals_in.ok() && normals_out.ok());
    if (normals_in.ok() && normals_out.ok()) {
      EXPECT_TRUE(quality::ExtremesNoWorse(quality::ComputeQualityFloors(out, *normals_out),
                                           quality::ComputeQualityFloors(in, *normals_in)));
      for (int32_t e = 0; e < in.NumElements(); ++e) {
        std::array<Vec3, 4> a, b;
        const int nc = in.NumCorners(e);
        bool touches = false;
        for (int k = 0; k < nc; ++k) {
          const int32_t v = in.element_nodes[e][k];
          touches = touches || held[v];
          a[k] = in.xyz[v];
          b[k] = out.xyz[v];
        }
        double* mean = touches ? held_mean : free_mean;
        mean[0] += quality::Distortion(quality::Corners(a.data(), nc), (*normals_in)[e]);
        mean[1] += quality::Distortion(quality::Corners(b.data(), nc), (*normals_out)[e]);
        ++(touches ? n_touching : n_free);
      }
      for (int i = 0; i < 2; ++i) {
        free_mean[i] /= std::max(n_free, 1);
        held_mean[i] /= std::max(n_touching, 1);
      }
    }

    // Nodes on their entities (a fresh binding; curve nodes off their polylines by at most the
    // Hermite lift), vertex nodes unmoved.
    EXPECT_TRUE(testing::NodesOnTheirEntities(in, out, loaded_.geometry, run->max_lift_deviation));

    // The report counts the held nodes, by reason.
    v1::SmoothingReport report;
    ToProto(*run, options, &report);
    cli::AddFixedNodeReasons(fixed, &report);
    EXPECT_EQ(report.fixed_nodes().total(), static_cast<int64_t>(fixed.nodes.size()));
    std::map<std::string, int64_t> counted;
    for (const v1::FixedNodeReason& r : report.fixed_nodes().by_reason()) {
      counted[r.reason()] = r.count();
    }
    EXPECT_EQ(counted, reasons);

    const auto& d_in = Summary(run->before, quality::Metric::kDistortion);
    const auto& d_out = Summary(run->after, quality::Metric::kDistortion);
    const auto& d_free = Summary(free_run->after, quality::Metric::kDistortion);
    const auto& t_in = Summary(run->before, options.local.target.metric);
    const auto& t_out = Summary(run->after, options.local.target.metric);
    const auto& t_free = Summary(free_run->after, options.local.target.metric);
    std::printf(
        "[ %s %s %s ] held %zu (%d move when free), other moved %d; mean distortion "
        "%.4f -> %.4f (free run %.4f), of the %d elements touching no held node %.4f -> "
        "%.4f, of the %d others %.4f -> %.4f; failing %d -> %d (free run %d)\n",
        name_.c_str(), StageName(stage_).c_str(), label.c_str(), fixed.nodes.size(),
        moved_when_free, moved_other, d_in.mean, d_out.mean, d_free.mean, n_free, free_mean[0],
        free_mean[1], n_touching, held_mean[0], held_mean[1], t_in.failing, t_out.failing,
        t_free.failing);
    // The rest of the mesh: the extremes no worse and nothing inverted (above) in both stages;
    // stage both (whose local stage works on the failing elements) adds no failing element. The
    // global stage promises no more than the extremes: with the nodes around an element held its
    // energy minimum can lower that element's distortion (printed above, not checked).
    if (stage_ == SmoothStage::kBoth) {
      EXPECT_LE(t_out.failing, t_in.failing);
    }
    return std::move(*run);
  }

  // --select: `selected` flags the elements; `fixed` is what AddUnselectedNodes held. Checks the
  // held nodes are exactly the nodes of unselected elements, runs, and checks the unselected
  // elements come back bit-identical and (stage both) the selection fails no more elements.
  // `also_held` / `also_reasons`: what `fixed` held before the selection (a deck's connections).
  void RunSelection(const std::string& label, const ShellMesh& in,
                    const std::vector<bool>& selected, const FixedNodeSet& fixed,
                    const std::set<int32_t>& also_held = {},
                    std::map<std::string, int64_t> also_reasons = {}) {
    SCOPED_TRACE(label);
    const std::set<int32_t> outside = NodesOutside(in, selected);
    ASSERT_FALSE(outside.empty()) << "the selection selects the whole mesh";
    std::set<int32_t> expected = outside;
    expected.insert(also_held.begin(), also_held.end());
    ASSERT_EQ(std::vector<int32_t>(expected.begin(), expected.end()), fixed.nodes)
        << "AddUnselectedNodes held other nodes than those of the unselected elements";
    also_reasons[kNotSelectedReason] = static_cast<int64_t>(outside.size());
    const SmoothResult run = RunAnchored(label, in, fixed, also_reasons);
    if (run.mesh.NumNodes() != in.NumNodes()) return;
    int changed = 0, sel_in = 0, sel_out = 0, n_selected = 0;
    for (int32_t e = 0; e < in.NumElements(); ++e) {
      if (selected[e]) continue;
      bool same = true;
      for (int k = 0; k < in.NumCorners(e); ++k) {
        const int32_t v = in.element_nodes[e][k];
        same = same && SameBits(run.mesh.xyz[v], in.xyz[v]);
      }
      changed += !same;
    }
    EXPECT_EQ(changed, 0) << "unselected elements that changed";
    const std::vector<bool> f_in = FailingFlags(in, brep(), options_.local.target);
    const std::vector<bool> f_out = FailingFlags(run.mesh, brep(), options_.local.target);
    for (int32_t e = 0; e < in.NumElements(); ++e) {
      if (!selected[e]) continue;
      ++n_selected;
      sel_in += f_in[e];
      sel_out += f_out[e];
    }
    std::printf("[ %s %s %s ] %d of %d elements selected; their failing %d -> %d\n", name_.c_str(),
                StageName(stage_).c_str(), label.c_str(), n_selected, in.NumElements(), sel_in,
                sel_out);
    if (stage_ == SmoothStage::kBoth) {
      EXPECT_LE(sel_out, sel_in) << "the selection fails more elements after smoothing";
    }
  }

  // Writes the element tags of the flagged elements as an id file and selects them with
  // `--select elements=FILE` (AddUnselectedNodes).
  absl::StatusOr<FixedNodeSet> SelectElementsFile(const ShellMesh& mesh,
                                                  const std::vector<bool>& selected,
                                                  const std::string& file) {
    const fs::path path = scratch_ / file;
    {
      std::ofstream ids(path);
      ids << "# selected elements\n";
      for (int32_t e = 0; e < mesh.NumElements(); ++e) {
        if (selected[e]) ids << mesh.element_tags[e] << "\n";
      }
    }
    auto selection = ParseElementSelection("elements=" + path.string());
    if (!selection.ok()) return selection.status();
    if (absl::Status s = ReadSelectedElements(*selection); !s.ok()) return s;
    FixedNodeSet fixed;
    if (absl::Status s = AddUnselectedNodes(mesh, nullptr, nullptr, *selection, fixed); !s.ok()) {
      return s;
    }
    return fixed;
  }

  std::string name_;
  SmoothStage stage_ = SmoothStage::kBoth;
  testing::LoadedCase loaded_;
  fs::path scratch_;
  SmoothOptions options_;
};

// --fix-nodes: every 7th node off the B-rep vertices (index order) and every 3rd curve node.
TEST_P(AnchorsCase, FixNodesStayBitIdentical) {
  const ShellMesh& in = loaded_.mesh;
  std::set<int32_t> chosen;
  int off_vertex = 0, on_curve = 0;
  for (int32_t v = 0; v < in.NumNodes(); ++v) {
    const EntityDim dim = in.classification[v].dim;
    if (dim == EntityDim::kVertex) continue;
    if (off_vertex++ % 7 == 0) chosen.insert(v);
    if (dim == EntityDim::kCurve && on_curve++ % 3 == 0) chosen.insert(v);
  }
  ASSERT_GT(on_curve, 0);
  const fs::path file = scratch_ / "fixed.txt";
  {
    std::ofstream ids(file);
    ids << "# every 7th node off the vertices, every 3rd curve node\n";
    for (int32_t v : chosen) ids << in.node_tags[v] << "\n";
  }
  auto listed = cli::ReadNodeIdFile(file);
  ASSERT_TRUE(listed.ok()) << listed.status();
  FixedNodeSet fixed;
  ASSERT_TRUE(cli::AddListedMeshNodes(in, *listed, file, fixed).ok());
  ASSERT_EQ(fixed.nodes, std::vector<int32_t>(chosen.begin(), chosen.end()));
  int curve_held = 0;
  for (int32_t v : chosen) curve_held += in.classification[v].dim == EntityDim::kCurve;
  EXPECT_GT(curve_held, 0);
  RunAnchored("fix-nodes", in, fixed,
              {{cli::kFixNodesReason, static_cast<int64_t>(chosen.size())}});
}

// --fix-set: physical groups added to the case's mesh file, read back as the CLI reads them.
TEST_P(AnchorsCase, FixSetStaysBitIdentical) {
  const ShellMesh& loaded = loaded_.mesh;
  const int32_t n_elements = loaded.NumElements();
  // The face of most failing elements among the faces holding at most half the mesh.
  const std::vector<bool> failing = FailingFlags(loaded, brep(), options_.local.target);
  std::map<int, std::pair<int, int>> per_face;  // face -> (failing, elements)
  for (int32_t e = 0; e < n_elements; ++e) {
    auto& [f, total] = per_face[loaded.element_face[e]];
    f += failing[e];
    ++total;
  }
  int flange = 0;
  std::pair<int, int> best{-1, -1};
  for (const auto& [face, counts] : per_face) {
    if (2 * counts.second > n_elements) continue;
    if (counts > best) {
      best = counts;
      flange = face;
    }
  }
  // The curve with most nodes outside the flange's closure (else the curve with most nodes).
  const std::set<int32_t> flange_nodes =
      flange != 0 ? GroupNodes(loaded, EntityDim::kFace, flange) : std::set<int32_t>{};
  std::map<int, std::pair<int, int>> per_curve;  // curve -> (nodes outside the flange, nodes)
  for (int32_t v = 0; v < loaded.NumNodes(); ++v) {
    if (loaded.classification[v].dim != EntityDim::kCurve) continue;
    auto& [outside, total] = per_curve[loaded.classification[v].tag];
    outside += flange_nodes.count(v) == 0;
    ++total;
  }
  int edge = 0;
  best = {-1, -1};
  for (const auto& [curve, counts] : per_curve) {
    if (counts > best) {
      best = counts;
      edge = curve;
    }
  }
  ASSERT_NE(edge, 0) << "no curve carries nodes";

  absl::StatusOr<MshDocument> doc = ReadMshFile(testing::CaseMesh(testing::CaseDir(name_)));
  ASSERT_TRUE(doc.ok()) << doc.status();
  std::vector<std::string> names;
  if (flange != 0) {
    const int s = doc->entities.SurfaceIndex(flange);
    ASSERT_GE(s, 0);
    doc->entities.surfaces[s].physical_tags.push_back(kFlangeTag);
    doc->physical_names.push_back({2, kFlangeTag, "Flange"});
    names.push_back("Flange");
  }
  const int c = doc->entities.CurveIndex(edge);
  ASSERT_GE(c, 0);
  doc->entities.curves[c].physical_tags.push_back(kEdgeTag);
  doc->physical_names.push_back({1, kEdgeTag, "Edge"});
  names.push_back("Edge");
  const fs::path path = scratch_ / "mesh_sets.msh";
  ASSERT_TRUE(WriteMshFile(*doc, path).ok());

  absl::StatusOr<ShellMesh> in = ReadMeshFile(path);
  ASSERT_TRUE(in.ok()) << in.status();
  ASSERT_EQ(in->node_tags, loaded.node_tags);
  ASSERT_EQ(in->xyz, loaded.xyz);
  auto sets = ReadInputSets(path);
  ASSERT_TRUE(sets.ok()) << sets.status();
  FixedNodeSet fixed;
  ASSERT_TRUE(AddSetNodes(*in, *sets, names, "--fix-set", fixed).ok());

  // The sets hold what MshSets promises.
  std::map<std::string, int64_t> reasons;
  std::set<int32_t> expected;
  if (flange != 0) {
    expected.insert(flange_nodes.begin(), flange_nodes.end());
    reasons[std::string(kFixSetReason) + " Flange"] = static_cast<int64_t>(flange_nodes.size());
  }
  const std::set<int32_t> edge_nodes = GroupNodes(*in, EntityDim::kCurve, edge);
  expected.insert(edge_nodes.begin(), edge_nodes.end());
  reasons[std::string(kFixSetReason) + " Edge"] = static_cast<int64_t>(edge_nodes.size());
  ASSERT_EQ(fixed.nodes, std::vector<int32_t>(expected.begin(), expected.end()));
  std::printf("[ %s %s fix-set ] Flange = face %d (%zu nodes), Edge = curve %d (%zu nodes)\n",
              name_.c_str(), StageName(stage_).c_str(), flange, flange_nodes.size(), edge,
              edge_nodes.size());
  RunAnchored("fix-set", *in, fixed, reasons);
}

// --select elements=FILE: every element of the faces of even rank (ascending tag); a case of one
// face: the first half of its elements.
TEST_P(AnchorsCase, SelectHalfTheFacesLeavesTheRestBitIdentical) {
  const ShellMesh& in = loaded_.mesh;
  const std::vector<int> faces = ElementFaces(in);
  std::set<int> chosen;
  for (size_t i = 0; i < faces.size(); i += 2) chosen.insert(faces[i]);
  std::vector<bool> selected(static_cast<size_t>(in.NumElements()), false);
  for (int32_t e = 0; e < in.NumElements(); ++e) {
    selected[e] =
        faces.size() > 1 ? chosen.count(in.element_face[e]) != 0 : e < in.NumElements() / 2;
  }
  auto fixed = SelectElementsFile(in, selected, "half_faces.txt");
  ASSERT_TRUE(fixed.ok()) << fixed.status();
  RunSelection("select half the faces", in, selected, *fixed);
}

// --select set=Half: a surface physical group on the faces of odd rank (ascending tag: the other
// half than elements= above) added to the case's mesh file and read back with ReadInputSets; the
// group's elements are the selection. A case of one face: the group on it selects the whole mesh
// and holds nothing.
TEST_P(AnchorsCase, SelectSetLeavesTheRestBitIdentical) {
  const std::vector<int> faces = ElementFaces(loaded_.mesh);
  absl::StatusOr<MshDocument> doc = ReadMshFile(testing::CaseMesh(testing::CaseDir(name_)));
  ASSERT_TRUE(doc.ok()) << doc.status();
  std::set<int> chosen;
  for (size_t i = faces.size() > 1 ? 1 : 0; i < faces.size(); i += 2) {
    chosen.insert(faces[i]);
    const int s = doc->entities.SurfaceIndex(faces[i]);
    ASSERT_GE(s, 0);
    doc->entities.surfaces[s].physical_tags.push_back(kHalfTag);
  }
  doc->physical_names.push_back({2, kHalfTag, "Half"});
  const fs::path path = scratch_ / "mesh_half.msh";
  ASSERT_TRUE(WriteMshFile(*doc, path).ok());
  absl::StatusOr<ShellMesh> in = ReadMeshFile(path);
  ASSERT_TRUE(in.ok()) << in.status();
  ASSERT_EQ(in->xyz, loaded_.mesh.xyz);
  auto sets = ReadInputSets(path);
  ASSERT_TRUE(sets.ok()) << sets.status();
  auto selection = ParseElementSelection("set=Half");
  ASSERT_TRUE(selection.ok()) << selection.status();
  FixedNodeSet fixed;
  ASSERT_TRUE(AddUnselectedNodes(*in, nullptr, &*sets, *selection, fixed).ok());
  if (faces.size() == 1) {
    EXPECT_TRUE(fixed.nodes.empty()) << "a group of the only face selects the whole mesh";
    EXPECT_TRUE(fixed.reasons.empty());
    return;
  }
  std::vector<bool> selected(static_cast<size_t>(in->NumElements()), false);
  for (int32_t e = 0; e < in->NumElements(); ++e) {
    selected[e] = chosen.count(in->element_face[e]) != 0;
  }
  RunSelection("select set (msh group)", *in, selected, fixed);
}

// --select elements=FILE: the elements failing the local target on input and the elements that
// share a node with them.
TEST_P(AnchorsCase, SelectFailingNeighbourhoodLeavesTheRestBitIdentical) {
  const ShellMesh& in = loaded_.mesh;
  const std::vector<bool> failing = FailingFlags(in, brep(), options_.local.target);
  std::vector<bool> touched(static_cast<size_t>(in.NumNodes()), false);
  int n_failing = 0;
  for (int32_t e = 0; e < in.NumElements(); ++e) {
    if (!failing[e]) continue;
    ++n_failing;
    for (int k = 0; k < in.NumCorners(e); ++k) touched[in.element_nodes[e][k]] = true;
  }
  ASSERT_GT(n_failing, 0) << "no element fails the local target on input";
  std::vector<bool> selected(static_cast<size_t>(in.NumElements()), false);
  for (int32_t e = 0; e < in.NumElements(); ++e) {
    for (int k = 0; k < in.NumCorners(e); ++k)
      selected[e] = selected[e] || touched[in.element_nodes[e][k]];
  }
  auto fixed = SelectElementsFile(in, selected, "neighbourhood.txt");
  ASSERT_TRUE(fixed.ok()) << fixed.status();
  RunSelection("select failing neighbourhood", in, selected, *fixed);
}

// --select pid=: the case written as a Nastran deck (free field, so coordinates round-trip bit for
// bit; PID = face tag, a one-face case split in two PIDs by element index), read as `smooth` reads
// a deck (ReadDeckJob, classification by projection), with the PIDs of even rank selected and an
// SPC1 on every 5th node inside the selection (held under "SPC1" as well).
TEST_P(AnchorsCase, SelectPidOnDeckLeavesTheRestBitIdentical) {
  ShellMesh written = loaded_.mesh;
  if (ElementFaces(written).size() == 1) {
    for (int32_t e = written.NumElements() / 2; e < written.NumElements(); ++e) {
      written.element_face[e] += 1;
    }
  }
  const std::vector<int> pids = ElementFaces(written);
  ASSERT_GT(pids.size(), 1u);
  std::string select = "pid=";
  std::set<int64_t> chosen;
  for (size_t i = 0; i < pids.size(); i += 2) {
    if (i > 0) select += ',';
    select += std::to_string(pids[i]);
    chosen.insert(pids[i]);
  }
  // Every 5th node of the selection's interior (touching no unselected element) constrained by
  // an SPC1, so the deck's connection nodes are held inside the selection too.
  std::vector<bool> selected_written(static_cast<size_t>(written.NumElements()), false);
  for (int32_t e = 0; e < written.NumElements(); ++e) {
    selected_written[e] = chosen.count(written.element_face[e]) != 0;
  }
  const std::set<int32_t> outside_written = NodesOutside(written, selected_written);
  std::set<int64_t> spc_tags;
  int interior = 0;
  for (int32_t v = 0; v < written.NumNodes(); ++v) {
    if (outside_written.count(v) == 0 && interior++ % 5 == 0) spc_tags.insert(written.node_tags[v]);
  }
  ASSERT_FALSE(spc_tags.empty());
  const fs::path path = scratch_ / "case.bdf";
  ASSERT_TRUE(WriteNastranFile(written, path, NastranFormat::kFreeField).ok());
  {
    std::string text = testing::ReadFileContent(path);
    const size_t end = text.rfind("ENDDATA");
    ASSERT_NE(end, std::string::npos);
    std::string spc;
    for (int64_t tag : spc_tags) spc += "SPC1,1,123456," + std::to_string(tag) + "\n";
    text.insert(end, spc);
    std::ofstream(path, std::ios::trunc) << text;
  }

  auto job = cli::ReadDeckJob(path, /*move_connected=*/false, {}, {});
  ASSERT_TRUE(job.ok()) << job.status();
  ShellMesh in = job->mesh.mesh;
  ASSERT_EQ(in.NumElements(), written.NumElements());
  ASSERT_EQ(static_cast<int32_t>(job->deck.shells.size()), in.NumElements());
  std::set<int32_t> spc_nodes;
  for (int32_t v = 0; v < in.NumNodes(); ++v) {
    if (spc_tags.count(in.node_tags[v]) != 0) spc_nodes.insert(v);
  }
  ASSERT_EQ(spc_nodes.size(), spc_tags.size());
  ASSERT_EQ(job->fixed.nodes, std::vector<int32_t>(spc_nodes.begin(), spc_nodes.end()));
  auto projection = ClassifyByProjection(in, *loaded_.geometry, options_.locate);
  ASSERT_TRUE(projection.ok()) << projection.status();

  std::vector<int64_t> parts;
  std::vector<bool> selected(static_cast<size_t>(in.NumElements()), false);
  for (int32_t e = 0; e < in.NumElements(); ++e) {
    parts.push_back(job->deck.shells[e].part);
    selected[e] = chosen.count(parts.back()) != 0;
  }
  auto selection = ParseElementSelection(select);
  ASSERT_TRUE(selection.ok()) << selection.status();
  const InputSets sets = DeckSets(job->deck);
  // As `smooth` does: the selection's held nodes join the deck's fixed nodes.
  FixedNodeSet fixed = job->fixed;
  ASSERT_TRUE(AddUnselectedNodes(in, &job->deck, &sets, *selection, fixed).ok());
  RunSelection("select pid (deck)", in, selected, fixed, spc_nodes,
               {{"SPC1", static_cast<int64_t>(spc_nodes.size())}});
}

std::vector<Param> Params() {
  std::vector<Param> out;
  for (const std::string& name : testing::AllCases()) {
#ifdef SHELLSMOOTH_SLOW_CASES
    if (name != kLargeCase) continue;
#else
    if (name == kLargeCase) continue;
#endif
    for (SmoothStage s : {SmoothStage::kGlobal, SmoothStage::kBoth}) out.emplace_back(name, s);
  }
  return out;
}

std::string ParamName(const ::testing::TestParamInfo<Param>& info) {
  return std::get<0>(info.param) + "_" + StageName(std::get<1>(info.param));
}

INSTANTIATE_TEST_SUITE_P(Cases, AnchorsCase, ::testing::ValuesIn(Params()), ParamName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(AnchorsCase);

}  // namespace
}  // namespace shellsmooth
