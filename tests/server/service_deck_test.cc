// Analysis decks over the service (server/deck_job.h, docs/api.md "Analysis decks"): a Nastran
// deck built from the bundled sample (free-field GRIDs, CQUAD4 / CTRIA3 shells, SPC1, CONM2, an
// RBE2 to a node of its own, property and material cards, comments, a card the reader does not
// know) comes back whole: every line but the moved nodes' GRID lines byte-identical, connection
// nodes unmoved and counted by card; includes, a content of another format and a result format of
// another deck are INVALID_ARGUMENT; a deck job survives a restart on its state directory.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/deck/deck_mesh.h"
#include "core/deck/deck_reader.h"
#include "core/io/msh_reader.h"
#include "core/mesh/mesh_builder.h"
#include "server/deck_job.h"
#include "server/state_store.h"
#include "tests/server/service_test_support.h"

namespace shellsmooth::server {
namespace {

using testing::AwaitResult;
using testing::CallSmooth;
using testing::InProcessServer;
using testing::MakeParts;
using testing::SmoothCall;

std::string SampleGeometry() {
  return testing::ReadFileContent(
      testing::CaseGeometry(::shellsmooth::testing::BundledSampleDir()));
}

ShellMesh SampleMesh() {
  const std::string bytes =
      testing::ReadFileContent(testing::CaseMesh(::shellsmooth::testing::BundledSampleDir()));
  auto doc = ReadMsh(bytes, "sample");
  EXPECT_TRUE(doc.ok()) << doc.status();
  auto mesh = BuildShellMesh(*doc, "sample");
  EXPECT_TRUE(mesh.ok()) << mesh.status();
  return *std::move(mesh);
}

ServiceOptions SmallOptions() {
  ServiceOptions options;
  options.threads = 2;
  options.max_queue = 8;
  options.max_upload_bytes = int64_t{200} << 20;
  return options;
}

// The deck, and the ids of the nodes its connection cards reference.
struct SampleDeck {
  std::string text;
  int64_t spc = 0, mass = 0, rbe_a = 0, rbe_b = 0, rbe_master = 0;
  std::vector<std::string> other_lines;  // lines that are no GRID and must come back as sent
};

SampleDeck BuildDeck(const ShellMesh& mesh, const std::string& extra_line = "") {
  SampleDeck d;
  std::ostringstream out;
  out.precision(17);
  d.spc = mesh.node_tags[mesh.NumNodes() / 3];
  d.mass = mesh.node_tags[mesh.NumNodes() / 2];
  d.rbe_a = mesh.node_tags[mesh.NumNodes() / 4];
  d.rbe_b = mesh.node_tags[mesh.NumNodes() / 4 + 1];
  int64_t max_id = 0;
  for (int64_t t : mesh.node_tags) max_id = std::max(max_id, t);
  d.rbe_master = max_id + 1;
  d.other_lines = {"$ deck for the service test",
                   "SOL 101",
                   "CEND",
                   "BEGIN BULK",
                   "PSHELL  1       1       1.5",
                   "MAT1    1       210000.         0.3     7.85-9",
                   "SPC1    1       123456  " + std::to_string(d.spc),
                   "CONM2,7," + std::to_string(d.mass) + ",,0.25",
                   "RBE2,8," + std::to_string(d.rbe_master) + ",123456," + std::to_string(d.rbe_a) +
                       "," + std::to_string(d.rbe_b),
                   "ZZUNKNWN  1  2  3   odd spacing kept",
                   "$ end"};
  for (size_t i = 0; i < 4; ++i) out << d.other_lines[i] << "\n";
  if (!extra_line.empty()) out << extra_line << "\n";
  for (int32_t v = 0; v < mesh.NumNodes(); ++v) {
    out << "GRID," << mesh.node_tags[v] << ",," << mesh.xyz[v].x() << "," << mesh.xyz[v].y() << ","
        << mesh.xyz[v].z() << "\n";
  }
  out << "GRID," << d.rbe_master << ",,0.,0.,100.\n";
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    out << (mesh.NumCorners(e) == 4 ? "CQUAD4," : "CTRIA3,") << mesh.element_tags[e] << ","
        << mesh.element_face[e];
    for (int k = 0; k < mesh.NumCorners(e); ++k) {
      out << "," << mesh.node_tags[mesh.element_nodes[e][k]];
    }
    out << "\n";
  }
  for (size_t i = 4; i < d.other_lines.size(); ++i) out << d.other_lines[i] << "\n";
  out << "ENDDATA\n";
  d.text = out.str();
  return d;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

v1::UploadSpec DeckSpec(v1::FileFormat result = v1::FILE_FORMAT_UNSPECIFIED) {
  v1::UploadSpec spec;
  spec.set_label("deck");
  spec.set_result_format(result);
  return spec;
}

TEST(ServiceDeck, TheDeckComesBackWholeWithOnlyMovedGrids) {
  InProcessServer server(SmallOptions());
  const ShellMesh mesh = SampleMesh();
  const SampleDeck deck = BuildDeck(mesh);
  v1::UploadSpec spec = DeckSpec();
  SmoothCall call = CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), deck.text, 4 << 10,
                                                        v1::FILE_FORMAT_NASTRAN));
  ASSERT_TRUE(call.status.ok()) << call.status.error_message();
  const std::vector<std::string> sent = Lines(deck.text), got = Lines(call.result);
  ASSERT_EQ(sent.size(), got.size());
  const std::set<std::string> held = {std::to_string(deck.spc), std::to_string(deck.mass),
                                      std::to_string(deck.rbe_a), std::to_string(deck.rbe_b),
                                      std::to_string(deck.rbe_master)};
  int changed = 0;
  for (size_t i = 0; i < sent.size(); ++i) {
    if (sent[i] == got[i]) continue;
    ++changed;
    ASSERT_EQ(sent[i].rfind("GRID,", 0), 0u) << "line " << i + 1 << " changed: " << got[i];
    const std::string id = sent[i].substr(5, sent[i].find(',', 5) - 5);
    EXPECT_EQ(held.count(id), 0u) << "connection node " << id << " moved";
    EXPECT_EQ(got[i].rfind("GRID," + id + ",,", 0), 0u) << got[i];
  }
  EXPECT_GT(changed, 10);
  for (const std::string& line : deck.other_lines) {
    EXPECT_NE(("\n" + call.result).find("\n" + line + "\n"), std::string::npos) << line;
  }
  // The connection nodes of the shells by card (the RBE2 master is no shell node).
  std::map<std::string, int64_t> reasons;
  for (const v1::FixedNodeReason& r : call.report.fixed_nodes().by_reason()) {
    reasons[r.reason()] = r.count();
  }
  EXPECT_EQ(call.report.fixed_nodes().total(), 4);
  EXPECT_EQ(reasons, (std::map<std::string, int64_t>{{"CONM2", 1}, {"RBE2", 2}, {"SPC1", 1}}));
  EXPECT_EQ(call.report.after().inverted(), 0);

  // MSH: the shell mesh alone, its elements on the PIDs as sent.
  v1::UploadSpec msh = DeckSpec(v1::FILE_FORMAT_MSH);
  SmoothCall as_msh = CallSmooth(server.stub(), MakeParts(&msh, SampleGeometry(), deck.text,
                                                          64 << 10, v1::FILE_FORMAT_NASTRAN));
  ASSERT_TRUE(as_msh.status.ok()) << as_msh.status.error_message();
  auto doc = ReadMsh(as_msh.result, "result");
  ASSERT_TRUE(doc.ok()) << doc.status();
  auto result = BuildShellMesh(*doc, "result");
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->NumNodes(), mesh.NumNodes());
  EXPECT_EQ(result->element_tags, mesh.element_tags);
  EXPECT_EQ(result->element_face, mesh.element_face);
}

TEST(ServiceDeck, FixedNodeTagsAndMoveConnectedNodes) {
  InProcessServer server(SmallOptions());
  const ShellMesh mesh = SampleMesh();
  const SampleDeck deck = BuildDeck(mesh);
  v1::UploadSpec spec = DeckSpec();
  spec.mutable_options()->set_move_connected_nodes(true);
  spec.mutable_options()->add_fixed_node_tags(mesh.node_tags[5]);
  spec.mutable_options()->add_fixed_node_tags(deck.rbe_master);  // no shell node: counts 0
  SmoothCall call = CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), deck.text,
                                                        64 << 10, v1::FILE_FORMAT_NASTRAN));
  ASSERT_TRUE(call.status.ok()) << call.status.error_message();
  ASSERT_EQ(call.report.fixed_nodes().by_reason_size(), 1);
  EXPECT_EQ(call.report.fixed_nodes().by_reason(0).reason(), "fixed_node_tags");
  EXPECT_EQ(call.report.fixed_nodes().by_reason(0).count(), 1);
  EXPECT_EQ(call.report.fixed_nodes().total(), 1);
  // The connection nodes may move now; the listed one stays.
  const std::vector<std::string> sent = Lines(deck.text), got = Lines(call.result);
  ASSERT_EQ(sent.size(), got.size());
  const std::string listed = "GRID," + std::to_string(mesh.node_tags[5]) + ",";
  for (size_t i = 0; i < sent.size(); ++i) {
    if (sent[i].rfind(listed, 0) == 0) {
      EXPECT_EQ(sent[i], got[i]);
    }
  }

  spec.mutable_options()->add_fixed_node_tags(987654321);
  SmoothCall bad = CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), deck.text, 64 << 10,
                                                       v1::FILE_FORMAT_NASTRAN));
  EXPECT_EQ(bad.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(bad.status.error_message().find("fixed_node_tags[2]: node tag 987654321"),
            std::string::npos)
      << bad.status.error_message();
}

TEST(ServiceDeck, IncludesOtherFormatsAndOtherResultFormatsAreInvalidArgument) {
  InProcessServer server(SmallOptions());
  const ShellMesh mesh = SampleMesh();
  v1::UploadSpec spec = DeckSpec();
  // Line 5: after the four head lines.
  const SampleDeck with_include = BuildDeck(mesh, "INCLUDE 'parts/more.bdf'");
  SmoothCall include = CallSmooth(
      server.stub(),
      MakeParts(&spec, SampleGeometry(), with_include.text, 64 << 10, v1::FILE_FORMAT_NASTRAN));
  EXPECT_EQ(include.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(include.status.error_message().find("mesh upload:5: INCLUDE 'parts/more.bdf'"),
            std::string::npos)
      << include.status.error_message();
  EXPECT_NE(include.status.error_message().find("inline"), std::string::npos);

  const SampleDeck deck = BuildDeck(mesh);
  SmoothCall mismatch = CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), deck.text,
                                                            64 << 10, v1::FILE_FORMAT_LSDYNA));
  EXPECT_EQ(mismatch.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(mismatch.status.error_message().find("declared FILE_FORMAT_LSDYNA"), std::string::npos)
      << mismatch.status.error_message();
  EXPECT_NE(mismatch.status.error_message().find("Nastran"), std::string::npos)
      << mismatch.status.error_message();

  SmoothCall as_msh = CallSmooth(
      server.stub(), MakeParts(&spec, SampleGeometry(), deck.text, 64 << 10, v1::FILE_FORMAT_MSH));
  EXPECT_EQ(as_msh.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(as_msh.status.error_message().find(
                "declared FILE_FORMAT_MSH but the content is a FILE_FORMAT_NASTRAN deck (line 2)"),
            std::string::npos)
      << as_msh.status.error_message();

  v1::UploadSpec abaqus = DeckSpec(v1::FILE_FORMAT_ABAQUS);
  SmoothCall other = CallSmooth(server.stub(), MakeParts(&abaqus, SampleGeometry(), deck.text,
                                                         64 << 10, v1::FILE_FORMAT_NASTRAN));
  EXPECT_EQ(other.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(other.status.error_message().find("spec.result_format"), std::string::npos)
      << other.status.error_message();
}

// An MSH upload may ask for its smoothed shell mesh as an LS-DYNA or Abaqus mesh (the CLI's
// writers): the result reads back with the deck readers as the MSH result's nodes and shells.
TEST(ServiceDeck, AnMshUploadGivesItsMeshInEveryDeckFormat) {
  InProcessServer server(SmallOptions());
  const std::string msh =
      testing::ReadFileContent(testing::CaseMesh(::shellsmooth::testing::BundledSampleDir()));
  v1::UploadSpec as_msh = DeckSpec(v1::FILE_FORMAT_MSH);
  const SmoothCall reference = CallSmooth(server.stub(), MakeParts(&as_msh, SampleGeometry(), msh));
  ASSERT_TRUE(reference.status.ok()) << reference.status.error_message();
  auto doc = ReadMsh(reference.result, "result");
  ASSERT_TRUE(doc.ok()) << doc.status();
  auto expected = BuildShellMesh(*doc, "result");
  ASSERT_TRUE(expected.ok()) << expected.status();
  std::map<int64_t, Vec3> at;
  for (int32_t v = 0; v < expected->NumNodes(); ++v) at[expected->node_tags[v]] = expected->xyz[v];
  for (const auto& [format, deck_format] :
       {std::pair{v1::FILE_FORMAT_LSDYNA, deck::DeckFormat::kLsDyna},
        std::pair{v1::FILE_FORMAT_ABAQUS, deck::DeckFormat::kAbaqus}}) {
    SCOPED_TRACE(v1::FileFormat_Name(format));
    v1::UploadSpec spec = DeckSpec(format);
    const SmoothCall call = CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), msh));
    ASSERT_TRUE(call.status.ok()) << call.status.error_message();
    auto deck = deck::ReadDeck(call.result, "result", deck_format, nullptr);
    ASSERT_TRUE(deck.ok()) << deck.status();
    auto mesh = deck::BuildDeckMesh(*deck);
    ASSERT_TRUE(mesh.ok()) << mesh.status();
    EXPECT_EQ(mesh->mesh.NumElements(), expected->NumElements());
    EXPECT_EQ(mesh->mesh.NumNodes(), static_cast<int32_t>(at.size()));
    double worst = 0.0;
    for (int32_t v = 0; v < mesh->mesh.NumNodes(); ++v) {
      auto it = at.find(mesh->mesh.node_tags[v]);
      ASSERT_NE(it, at.end()) << "node " << mesh->mesh.node_tags[v];
      worst = std::max(worst, (it->second - mesh->mesh.xyz[v]).cwiseAbs().maxCoeff());
    }
    EXPECT_LE(worst, 1e-12);
  }
}

TEST(ServiceDeck, SniffFormatTellsByTheFirstTellingLine) {
  int64_t line = 0;
  EXPECT_EQ(SniffFormat("$ comment\nSOL 101\nCEND\n", &line), v1::FILE_FORMAT_NASTRAN);
  EXPECT_EQ(line, 2);
  // A large-field continuation before any GRID is no keyword.
  EXPECT_EQ(SniffFormat("CORD2R* 5\n*,0.,0.,1.\n*G1     1.0\nGRID,1,,0.,0.,0.\n", &line),
            v1::FILE_FORMAT_NASTRAN);
  EXPECT_EQ(line, 4);
  EXPECT_EQ(SniffFormat("$ title\n*KEYWORD\n*NODE\n", &line), v1::FILE_FORMAT_LSDYNA);
  EXPECT_EQ(SniffFormat("*NODE\n1,0,0,0\n*ELEMENT_SHELL\n", &line), v1::FILE_FORMAT_LSDYNA);
  EXPECT_EQ(line, 3);
  EXPECT_EQ(SniffFormat("** comment\n*Heading\n", &line), v1::FILE_FORMAT_ABAQUS);
  EXPECT_EQ(SniffFormat("*NODE\n 1, 0., 0., 0.\n*Element, type=S4R\n", &line),
            v1::FILE_FORMAT_ABAQUS);
  EXPECT_EQ(line, 3);
  EXPECT_EQ(SniffFormat("$MeshFormat\n4.1 0 8\n", &line), v1::FILE_FORMAT_MSH);
  EXPECT_EQ(SniffFormat("*NODE\n1,0,0,0\n", &line), v1::FILE_FORMAT_UNSPECIFIED);
  EXPECT_EQ(SniffFormat("", nullptr), v1::FILE_FORMAT_UNSPECIFIED);
}

// A deck job whose outcome is lost runs again from its stored input after a restart (the deck
// and its spec replayed) and gives the same deck back.
TEST(ServiceDeck, ADeckJobRunsAgainFromTheStateDirectory) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("shellsmooth_deck_state_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const ShellMesh mesh = SampleMesh();
  const SampleDeck deck = BuildDeck(mesh);
  v1::UploadSpec spec = DeckSpec();
  std::string name, first;
  {
    auto store = StateStore::Open(dir);
    ASSERT_TRUE(store.ok()) << store.status();
    ServiceOptions options = SmallOptions();
    options.state_store = store->get();
    InProcessServer server(options);
    v1::Job job;
    const grpc::Status status = testing::Submit(
        server.stub(),
        MakeParts(&spec, SampleGeometry(), deck.text, 64 << 10, v1::FILE_FORMAT_NASTRAN), &job);
    ASSERT_TRUE(status.ok()) << status.error_message();
    name = job.name();
    std::string error;
    first = AwaitResult(server.stub(), name, &error);
    ASSERT_FALSE(first.empty()) << error;
  }
  // As if the server had stopped while the job ran: only its spec and input stay.
  int removed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "jobs")) {
    if (entry.path().extension() == ".outcome") removed += std::filesystem::remove(entry.path());
  }
  ASSERT_EQ(removed, 1);
  {
    auto store = StateStore::Open(dir);
    ASSERT_TRUE(store.ok()) << store.status();
    ServiceOptions options = SmallOptions();
    options.state_store = store->get();
    InProcessServer server(options);
    const std::vector<std::string> problems = server.service().RestoreState();
    EXPECT_TRUE(problems.empty()) << problems.front();
    std::string error;
    const std::string again = AwaitResult(server.stub(), name, &error);
    ASSERT_FALSE(again.empty()) << error;
    EXPECT_TRUE(again == first) << "the replayed deck job gives another deck";
    EXPECT_NE(again, deck.text);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shellsmooth::server
