// `shellsmooth batch` machinery: case list parsing, shard split, a batch with a broken case,
// resume after an interrupted run, fix-nodes=, fix-set= and select=, output names of deck cases,
// exit codes. Smoothing runs in-process on the bundled sample and two small bundled cases.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "client/batch_command.h"
#include "client/batch_remote.h"
#include "core/io/mesh_files.h"
#include "core/io/msh_reader.h"
#include "core/io/msh_writer.h"
#include "proto/convert/json.h"
#include "shellsmooth/v1/smoothing.pb.h"
#include "tests/common/test_data.h"
#include "tests/common/test_files.h"

namespace shellsmooth::cli {
namespace {
namespace fs = std::filesystem;
using Status = BatchCaseOutcome::Status;

fs::path Scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("shellsmooth_batch_" + name + "_" +
                                                    std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

std::map<std::string, BatchCaseOutcome> ByName(const std::vector<BatchCaseOutcome>& outcomes) {
  std::map<std::string, BatchCaseOutcome> m;
  for (const auto& o : outcomes) m[o.name] = o;
  return m;
}

TEST(ReadCaseListTest, ParsesNamesCommentsAndRelativePaths) {
  const fs::path dir = Scratch("list");
  WriteText(dir / "cases.txt",
            "# a comment line\n"
            "\n"
            "first a/geometry.msh a/mesh.msh   # trailing comment\n"
            "  /abs/b/geometry.msh\t/abs/b/mesh.msh\n");
  auto cases = ReadCaseList(dir / "cases.txt");
  ASSERT_TRUE(cases.ok()) << cases.status();
  ASSERT_EQ(cases->size(), 2u);
  EXPECT_EQ((*cases)[0].name, "first");
  EXPECT_EQ((*cases)[0].geometry, dir / "a/geometry.msh");
  EXPECT_EQ((*cases)[0].mesh, dir / "a/mesh.msh");
  EXPECT_EQ((*cases)[0].line, 3);
  EXPECT_EQ((*cases)[0].index, 0);
  EXPECT_EQ((*cases)[1].name, "b");  // from the mesh's folder
  EXPECT_EQ((*cases)[1].mesh, fs::path("/abs/b/mesh.msh"));
  EXPECT_EQ((*cases)[1].line, 4);
  EXPECT_EQ((*cases)[1].index, 1);
}

TEST(ReadCaseListTest, ErrorsNameFileAndLine) {
  const fs::path dir = Scratch("list_errors");
  WriteText(dir / "fields.txt", "a g.msh m.msh\nonly_one_field\n");
  auto fields = ReadCaseList(dir / "fields.txt");
  ASSERT_FALSE(fields.ok());
  EXPECT_NE(fields.status().message().find("fields.txt:2"), std::string::npos)
      << fields.status();

  WriteText(dir / "dup.txt", "x/geometry.msh x/mesh.msh\nx y/geometry.msh y/mesh.msh\n");
  auto dup = ReadCaseList(dir / "dup.txt");
  ASSERT_FALSE(dup.ok());
  EXPECT_NE(dup.status().message().find("dup.txt:2"), std::string::npos) << dup.status();
  EXPECT_NE(dup.status().message().find("duplicate"), std::string::npos) << dup.status();

  auto missing = ReadCaseList(dir / "nope.txt");
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
}

// `fix-nodes=FILE` after the paths: relative to the list's folder; given twice or empty is an
// error naming file and line.
TEST(ReadCaseListTest, FixNodesFileAfterThePaths) {
  const fs::path dir = Scratch("list_fix");
  WriteText(dir / "cases.txt",
            "held a/geometry.msh a/mesh.msh fix-nodes=a/ids.txt\n"
            "b/geometry.msh b/mesh.msh\n");
  auto cases = ReadCaseList(dir / "cases.txt");
  ASSERT_TRUE(cases.ok()) << cases.status();
  ASSERT_EQ(cases->size(), 2u);
  EXPECT_EQ((*cases)[0].name, "held");
  EXPECT_EQ((*cases)[0].fix_nodes, dir / "a/ids.txt");
  EXPECT_EQ((*cases)[0].mesh, dir / "a/mesh.msh");
  EXPECT_TRUE((*cases)[1].fix_nodes.empty());
  WriteText(dir / "twice.txt", "g.msh m.msh fix-nodes=a fix-nodes=b\n");
  auto twice = ReadCaseList(dir / "twice.txt");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.status().message().find("twice.txt:1: fix-nodes= given twice"),
            std::string::npos)
      << twice.status();
  WriteText(dir / "empty.txt", "\ng.msh m.msh fix-nodes=\n");
  auto empty = ReadCaseList(dir / "empty.txt");
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("empty.txt:2"), std::string::npos) << empty.status();
}

// A case's fix-nodes file: its nodes come back bit-identical, the report counts them, the file
// is part of the input hash (changing it redoes the case), and an id not in the mesh fails the
// case alone, naming file and line.
TEST(RunBatchTest, FixNodesHoldTheCaseNodes) {
  const fs::path dir = Scratch("fix_nodes");
  const fs::path sample = testing::BundledSampleDir();
  auto input = ReadMeshFile(testing::CaseMesh(sample));
  ASSERT_TRUE(input.ok()) << input.status();
  std::string ids;
  std::vector<int32_t> held;
  for (int32_t v = 1; v < input->NumNodes(); v += 4) {
    held.push_back(v);
    ids += std::to_string(input->node_tags[v]) + "\n";
  }
  WriteText(dir / "ids.txt", ids);
  WriteText(dir / "bad.txt", "# one id too many\n1\n987654321\n");
  const std::string paths =
      testing::CaseGeometry(sample).string() + " " + testing::CaseMesh(sample).string();
  WriteText(dir / "cases.txt", "held " + paths + " fix-nodes=ids.txt\nfree " + paths +
                                   "\nbad " + paths + " fix-nodes=bad.txt\n");
  auto cases = ReadCaseList(dir / "cases.txt");
  ASSERT_TRUE(cases.ok()) << cases.status();
  BatchRunOptions run;
  run.output_dir = dir / "out";
  auto first = RunBatch(*cases, InProcessSmoother(SmoothOptions{}), run, nullptr);
  ASSERT_TRUE(first.ok());
  auto by = ByName(*first);
  ASSERT_EQ(by["held"].status, Status::kOk) << by["held"].message;
  ASSERT_EQ(by["free"].status, Status::kOk) << by["free"].message;
  EXPECT_EQ(by["bad"].status, Status::kFailed);
  EXPECT_NE(by["bad"].message.find("bad.txt:3: node 987654321"), std::string::npos)
      << by["bad"].message;
  EXPECT_NE(by["held"].input_hash, by["free"].input_hash);
  auto held_out = ReadMeshFile(run.output_dir / "held" / "smoothed.msh");
  auto free_out = ReadMeshFile(run.output_dir / "free" / "smoothed.msh");
  ASSERT_TRUE(held_out.ok() && free_out.ok());
  int moved_free = 0;
  for (int32_t v : held) {
    EXPECT_EQ(held_out->xyz[v], input->xyz[v]) << "node " << input->node_tags[v];
    moved_free += free_out->xyz[v] != input->xyz[v];
  }
  EXPECT_GT(moved_free, 0) << "without the file those nodes move";
  v1::SmoothingReport report;
  ASSERT_TRUE(FromJson(testing::ReadFileContent(run.output_dir / "held" / "report.json"), &report)
                  .ok());
  EXPECT_EQ(report.fixed_nodes().total(), static_cast<int64_t>(held.size()));
  // Another fix-nodes file content: only that case is redone.
  WriteText(dir / "ids.txt", ids + std::to_string(input->node_tags[0]) + "\n");
  WriteText(dir / "bad.txt", "1\n");
  auto second = RunBatch(*cases, InProcessSmoother(SmoothOptions{}), run, nullptr);
  ASSERT_TRUE(second.ok());
  by = ByName(*second);
  EXPECT_EQ(by["held"].status, Status::kOk);
  EXPECT_EQ(by["free"].status, Status::kDone);
  EXPECT_EQ(by["bad"].status, Status::kOk) << by["bad"].message;
}

TEST(ReadCaseListTest, FixSetNamesAfterThePaths) {
  const fs::path dir = Scratch("fix_set_list");
  WriteText(dir / "cases.txt",
            "a g.msh m.msh fix-set=Flange,9\n"
            "b g.msh m.msh fix-set=Top fix-nodes=ids.txt\n"
            "c g.msh m.msh fix-nodes=ids.txt fix-set=Top\n");
  auto cases = ReadCaseList(dir / "cases.txt");
  ASSERT_TRUE(cases.ok()) << cases.status();
  ASSERT_EQ(cases->size(), 3u);
  EXPECT_EQ((*cases)[0].fix_sets, (std::vector<std::string>{"Flange", "9"}));
  EXPECT_TRUE((*cases)[0].fix_nodes.empty());
  for (int i : {1, 2}) {
    EXPECT_EQ((*cases)[i].fix_sets, std::vector<std::string>{"Top"});
    EXPECT_EQ((*cases)[i].fix_nodes, dir / "ids.txt");
  }
  for (const auto& [line, message] : std::vector<std::pair<std::string, std::string>>{
           {"a g.msh m.msh fix-set=\n", "an empty set name"},
           {"a g.msh m.msh fix-set=A,,B\n", "an empty set name"},
           {"a g.msh m.msh fix-set=A fix-set=B\n", "fix-set= given twice"},
       }) {
    WriteText(dir / "bad.txt", line);
    auto bad = ReadCaseList(dir / "bad.txt");
    ASSERT_FALSE(bad.ok()) << line;
    EXPECT_NE(bad.status().message().find("bad.txt:1"), std::string::npos) << bad.status();
    EXPECT_NE(bad.status().message().find(message), std::string::npos) << bad.status();
  }
}

// fix-set=: the named set of the case's mesh (here a physical group of an MSH file) stays where
// it is; the names are part of the input hash (another set redoes the case on resume).
// criteria=PRESET|FILE per case: a preset or a file (relative to the list), each case's report
// holds its set and the failing-any counts; a bad file fails only its case naming the criterion;
// a changed criteria file redoes only its case.
TEST(RunBatchTest, CriteriaPerCase) {
  const fs::path dir = Scratch("criteria");
  const fs::path sample = testing::BundledSampleDir();
  const std::string paths =
      testing::CaseGeometry(sample).string() + " " + testing::CaseMesh(sample).string();
  WriteText(dir / "shop.json",
            R"({"name": "shop", "criteria": [{"metric": "taper", "fail": 0.3}]})");
  WriteText(dir / "bad.json", R"({"criteria": [{"metric": "taper", "good": 0.1}]})");
  WriteText(dir / "cases.txt", "nx " + paths + " criteria=nx-nastran\nshop " + paths +
                                   " criteria=shop.json\nbad " + paths +
                                   " criteria=bad.json\nplain " + paths + "\n");
  auto cases = ReadCaseList(dir / "cases.txt");
  ASSERT_TRUE(cases.ok()) << cases.status();
  EXPECT_EQ((*cases)[0].criteria, "nx-nastran");
  EXPECT_EQ((*cases)[1].criteria, (dir / "shop.json").string());
  EXPECT_TRUE((*cases)[3].criteria.empty());
  for (const auto& [line, message] : std::vector<std::pair<std::string, std::string>>{
           {"a g.msh m.msh criteria=\n", "criteria= names no preset or file"},
           {"a g.msh m.msh criteria=abaqus criteria=x.json\n", "criteria= given twice"}}) {
    WriteText(dir / "bad_list.txt", line);
    auto bad = ReadCaseList(dir / "bad_list.txt");
    ASSERT_FALSE(bad.ok()) << line;
    EXPECT_NE(bad.status().message().find(message), std::string::npos) << bad.status();
  }
  BatchRunOptions run;
  run.output_dir = dir / "out";
  SmoothOptions options;
  options.stage = SmoothStage::kBoth;
  auto first = RunBatch(*cases, InProcessSmoother(options), run, nullptr);
  ASSERT_TRUE(first.ok());
  auto by = ByName(*first);
  ASSERT_EQ(by["nx"].status, Status::kOk) << by["nx"].message;
  ASSERT_EQ(by["shop"].status, Status::kOk) << by["shop"].message;
  ASSERT_EQ(by["plain"].status, Status::kOk) << by["plain"].message;
  EXPECT_EQ(by["bad"].status, Status::kFailed);
  EXPECT_NE(by["bad"].message.find("criteria=" + (dir / "bad.json").string() +
                                   ": criteria file: criteria[0] (taper): 'fail'"),
            std::string::npos)
      << by["bad"].message;
  for (const std::string& name : {std::string("nx"), std::string("shop")}) {
    v1::SmoothingReport report;
    ASSERT_TRUE(
        FromJson(testing::ReadFileContent(run.output_dir / name / "report.json"), &report).ok());
    ASSERT_TRUE(report.has_criteria()) << name;
    EXPECT_EQ(report.criteria().name(), name == "nx" ? "nx-nastran" : "shop");
    EXPECT_EQ(by[name].failing_before, report.criteria().failing_any_before());
    EXPECT_EQ(by[name].failing_after, report.criteria().failing_any_after());
    EXPECT_EQ(report.options().constraints_size(), 0) << "the set replaces the default constraints";
  }
  v1::SmoothingReport plain;
  ASSERT_TRUE(
      FromJson(testing::ReadFileContent(run.output_dir / "plain" / "report.json"), &plain).ok());
  EXPECT_FALSE(plain.has_criteria());
  EXPECT_NE(by["nx"].input_hash, by["plain"].input_hash);
  // Another criteria file content: only that case is redone (the bad one is retried).
  WriteText(dir / "shop.json",
            R"({"name": "shop", "criteria": [{"metric": "taper", "fail": 0.2}]})");
  auto second = RunBatch(*cases, InProcessSmoother(options), run, nullptr);
  ASSERT_TRUE(second.ok());
  by = ByName(*second);
  EXPECT_EQ(by["shop"].status, Status::kOk);
  EXPECT_EQ(by["nx"].status, Status::kDone);
  EXPECT_EQ(by["plain"].status, Status::kDone);
}

TEST(RunBatchTest, FixSetHoldsTheCaseSet) {
  const fs::path dir = Scratch("fix_set");
  const fs::path sample = testing::BundledSampleDir();
  auto doc = ReadMshFile(testing::CaseMesh(sample));
  ASSERT_TRUE(doc.ok()) << doc.status();
  const int surface = doc->entities.surfaces.at(0).tag;
  doc->entities.surfaces.at(0).physical_tags = {5};
  doc->physical_names.push_back({2, 5, "Flange"});
  ASSERT_TRUE(WriteMshFile(*doc, dir / "grouped.msh").ok());
  std::set<int64_t> flange;
  for (const MshElementBlock& b : doc->element_blocks) {
    if (b.entity_dim == 2 && b.entity_tag == surface) {
      flange.insert(b.node_tags.begin(), b.node_tags.end());
    }
  }
  const std::string paths = testing::CaseGeometry(sample).string() + " grouped.msh";
  WriteText(dir / "cases.txt", "held " + paths + " fix-set=Flange\nfree " + paths +
                                   "\nunknown " + paths + " fix-set=Nope\n");
  auto cases = ReadCaseList(dir / "cases.txt");
  ASSERT_TRUE(cases.ok()) << cases.status();
  BatchRunOptions run;
  run.output_dir = dir / "out";
  auto first = RunBatch(*cases, InProcessSmoother(SmoothOptions{}), run, nullptr);
  ASSERT_TRUE(first.ok());
  auto by = ByName(*first);
  ASSERT_EQ(by["held"].status, Status::kOk) << by["held"].message;
  ASSERT_EQ(by["free"].status, Status::kOk) << by["free"].message;
  EXPECT_EQ(by["unknown"].status, Status::kFailed);
  EXPECT_NE(by["unknown"].message.find("no node or element set named 'Nope'"), std::string::npos)
      << by["unknown"].message;
  EXPECT_NE(by["unknown"].message.find("Flange"), std::string::npos) << by["unknown"].message;
  EXPECT_NE(by["held"].input_hash, by["free"].input_hash);
  auto input = ReadMeshFile(dir / "grouped.msh");
  auto held_out = ReadMeshFile(run.output_dir / "held" / "smoothed.msh");
  auto free_out = ReadMeshFile(run.output_dir / "free" / "smoothed.msh");
  ASSERT_TRUE(input.ok() && held_out.ok() && free_out.ok());
  int moved_free = 0, moved_other = 0;
  for (int32_t v = 0; v < input->NumNodes(); ++v) {
    if (flange.count(input->node_tags[v]) != 0) {
      EXPECT_EQ(held_out->xyz[v], input->xyz[v]) << "node " << input->node_tags[v];
      moved_free += free_out->xyz[v] != input->xyz[v];
    } else {
      moved_other += held_out->xyz[v] != input->xyz[v];
    }
  }
  EXPECT_GT(moved_free, 0) << "without fix-set= those nodes move";
  EXPECT_GT(moved_other, 0) << "the nodes outside the set move";
  v1::SmoothingReport report;
  ASSERT_TRUE(FromJson(testing::ReadFileContent(run.output_dir / "held" / "report.json"), &report)
                  .ok());
  ASSERT_EQ(report.fixed_nodes().by_reason_size(), 1);
  EXPECT_EQ(report.fixed_nodes().by_reason(0).reason(), "fix-set Flange");
  EXPECT_EQ(report.fixed_nodes().by_reason(0).count(), static_cast<int64_t>(flange.size()));
  // Another set for "held": only that case is redone.
  WriteText(dir / "cases.txt", "held " + paths + " fix-set=Flange,5\nfree " + paths +
                                   "\nunknown " + paths + " fix-set=Nope\n");
  cases = ReadCaseList(dir / "cases.txt");
  ASSERT_TRUE(cases.ok()) << cases.status();
  auto second = RunBatch(*cases, InProcessSmoother(SmoothOptions{}), run, nullptr);
  ASSERT_TRUE(second.ok());
  by = ByName(*second);
  EXPECT_EQ(by["held"].status, Status::kOk) << by["held"].message;
  EXPECT_EQ(by["free"].status, Status::kDone);
}

// `select=SPEC` after the paths: an elements= file relative to the list's folder; given twice
// or a malformed SPEC is an error naming file and line and the field.
TEST(ReadCaseListTest, SelectAfterThePaths) {
  const fs::path dir = Scratch("list_select");
  WriteText(dir / "cases.txt",
            "a g.msh m.msh select=elements=sel/ids.txt fix-set=A\n"
            "b g.msh m.bdf select=pid=1,5\n"
            "c g.msh m.inp fix-nodes=n.txt select=set=A,B\n"
            "d g.msh m.msh select=elements=/abs/ids.txt\n");
  auto cases = ReadCaseList(dir / "cases.txt");
  ASSERT_TRUE(cases.ok()) << cases.status();
  ASSERT_EQ(cases->size(), 4u);
  EXPECT_EQ((*cases)[0].select, "elements=" + (dir / "sel/ids.txt").string());
  EXPECT_EQ((*cases)[0].fix_sets, std::vector<std::string>{"A"});
  EXPECT_EQ((*cases)[1].select, "pid=1,5");
  EXPECT_EQ((*cases)[2].select, "set=A,B");
  EXPECT_EQ((*cases)[2].fix_nodes, dir / "n.txt");
  EXPECT_EQ((*cases)[3].select, "elements=/abs/ids.txt");
  for (const auto& [line, message] : std::vector<std::pair<std::string, std::string>>{
           {"a g.msh m.msh select=pid=1 select=pid=2\n", "cases.txt:1: select= given twice"},
           {"\na g.msh m.msh select=parts=1\n",
            "cases.txt:2: select=parts=1: expected pid=ID[,ID...], elements=FILE"},
           {"a g.msh m.msh select=pid=1,,2\n", "cases.txt:1: select=pid=1,,2: an empty"},
           {"a g.msh m.msh select=set=\n", "cases.txt:1: select=set= '': expected NAME"},
           {"a g.msh m.msh select=elements=\n", "cases.txt:1: select=elements=: expected"}}) {
    WriteText(dir / "cases.txt", line);
    auto bad = ReadCaseList(dir / "cases.txt");
    ASSERT_FALSE(bad.ok()) << line;
    EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(bad.status().message().find(message), std::string::npos) << bad.status();
  }
}

// A deck case's output is the deck in its own format; the selection and the deck result are
// part of the input hash.
TEST(BatchOutputNameTest, DeckCasesWriteTheirOwnFormat) {
  BatchCase c;
  for (const auto& [mesh, name] : std::vector<std::pair<std::string, std::string>>{
           {"a/mesh.msh", "smoothed.msh"},   {"a/mesh.msh.gz", "smoothed.msh"},
           {"a/deck.bdf", "smoothed.bdf"},   {"a/deck.nas.gz", "smoothed.nas"},
           {"a/model.k", "smoothed.k"},      {"a/model.dyn", "smoothed.dyn"},
           {"a/job.inp", "smoothed.inp"},    {"a/deck.dat", "smoothed.dat"}}) {
    c.mesh = mesh;
    EXPECT_EQ(BatchOutputName(c), name) << mesh;
    EXPECT_EQ(IsDeckCase(c), name != "smoothed.msh") << mesh;
  }
  const fs::path dir = Scratch("select_hash");
  WriteText(dir / "g.msh", "g");
  WriteText(dir / "m.msh", "m");
  WriteText(dir / "ids.txt", "1 2\n");
  c = BatchCase{};
  c.geometry = dir / "g.msh";
  c.mesh = dir / "m.msh";
  const std::string plain = CaseInputHash(c, "o");
  c.select = "pid=1";
  const std::string pid = CaseInputHash(c, "o");
  c.select = "elements=" + (dir / "ids.txt").string();
  const std::string elements = CaseInputHash(c, "o");
  WriteText(dir / "ids.txt", "1 3\n");
  const std::string changed = CaseInputHash(c, "o");
  EXPECT_EQ(plain.size(), 64u);
  EXPECT_EQ(std::set<std::string>({plain, pid, elements, changed}).size(), 4u);
  c.select = "elements=" + (dir / "missing.txt").string();
  EXPECT_EQ(CaseInputHash(c, "o"), "");
}

TEST(SelectShardTest, ShardsCoverEveryCaseExactlyOnce) {
  std::vector<BatchCase> cases(23);
  for (int i = 0; i < 23; ++i) {
    cases[i].index = i;
    cases[i].name = "c" + std::to_string(i);
  }
  for (int shards = 1; shards <= 7; ++shards) {
    std::multiset<int> seen;
    for (int s = 0; s < shards; ++s) {
      const auto mine = SelectShard(cases, s, shards);
      // Balanced: sizes differ by at most one.
      EXPECT_LE(mine.size(), cases.size() / shards + 1);
      EXPECT_GE(mine.size(), cases.size() / shards);
      for (const auto& c : mine) {
        EXPECT_EQ(c.index % shards, s);
        seen.insert(c.index);
      }
    }
    ASSERT_EQ(seen.size(), cases.size()) << shards << " shards";
    for (int i = 0; i < 23; ++i) EXPECT_EQ(seen.count(i), 1u) << "case " << i;
  }
}

TEST(BatchExitCodeTest, CountsFailures) {
  std::vector<BatchCaseOutcome> outcomes(3);
  outcomes[0].status = Status::kOk;
  outcomes[1].status = Status::kDone;
  outcomes[2].status = Status::kOk;
  EXPECT_EQ(BatchExitCode(outcomes), 0);
  outcomes[2].status = Status::kFailed;
  EXPECT_EQ(BatchExitCode(outcomes), 11);
  std::vector<BatchCaseOutcome> many(70);  // default status: failed
  EXPECT_EQ(BatchExitCode(many), 60);
  EXPECT_EQ(BatchExitCode({}), 0);
}

// The bundled sample, two small bundled cases (when present) and a broken case.
fs::path WriteFastList(const fs::path& dir) {
  std::ostringstream list;
  const fs::path sample = testing::BundledSampleDir();
  list << "sample " << testing::CaseGeometry(sample).string() << " " << testing::CaseMesh(sample).string()
       << "\n";
  for (const char* name : {"sweep_channel", "s_offset_strip"}) {
    const fs::path d = testing::CaseDir(name);
    if (!d.empty()) list << testing::CaseGeometry(d).string() << " " << testing::CaseMesh(d).string() << "\n";
  }
  fs::create_directories(dir / "broken");
  WriteText(dir / "broken" / "mesh.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\ngarbage\n");
  list << "broken " << testing::CaseGeometry(sample).string() << " broken/mesh.msh\n";
  WriteText(dir / "cases.txt", list.str());
  return dir / "cases.txt";
}

TEST(RunBatchTest, BrokenCaseFailsAloneAndOutputsAreComplete) {
  const fs::path dir = Scratch("run");
  auto cases = ReadCaseList(WriteFastList(dir));
  ASSERT_TRUE(cases.ok()) << cases.status();
  BatchRunOptions run;
  run.output_dir = dir / "out";
  run.jobs = 2;
  std::ostringstream progress;
  auto outcomes = RunBatch(*cases, InProcessSmoother(SmoothOptions{}), run, &progress);
  ASSERT_TRUE(outcomes.ok()) << outcomes.status();
  ASSERT_EQ(outcomes->size(), cases->size());
  EXPECT_EQ(BatchExitCode(*outcomes), 11);
  for (size_t i = 0; i < cases->size(); ++i) {
    const BatchCaseOutcome& o = (*outcomes)[i];
    EXPECT_EQ(o.name, (*cases)[i].name);  // list order kept
    const fs::path case_dir = run.output_dir / o.name;
    if (o.name == "broken") {
      EXPECT_EQ(o.status, Status::kFailed);
      EXPECT_NE(o.message.find("mesh.msh"), std::string::npos) << o.message;
      EXPECT_FALSE(fs::exists(case_dir / "report.json"));
      EXPECT_TRUE(fs::exists(case_dir / "error.txt"));
      continue;
    }
    ASSERT_EQ(o.status, Status::kOk) << o.name << ": " << o.message;
    EXPECT_GT(o.seconds, 0.0);
    EXPECT_GE(o.failing_before, 0);
    EXPECT_GE(o.failing_after, 0);
    // The smoothed mesh has the input's elements; the report parses and matches the counts.
    auto in = ReadMeshFile((*cases)[i].mesh);
    auto out = ReadMeshFile(case_dir / "smoothed.msh");
    ASSERT_TRUE(in.ok() && out.ok());
    EXPECT_EQ(in->NumElements(), out->NumElements());
    v1::SmoothingReport report;
    ASSERT_TRUE(FromJson(testing::ReadFileContent(case_dir / "report.json"), &report).ok());
    EXPECT_EQ(report.before().metrics().at("taper").failing(), o.failing_before);
    EXPECT_EQ(report.after().metrics().at("taper").failing(), o.failing_after);
    EXPECT_EQ(report.after().elements(), in->NumElements());
  }
  // No temporary files left behind.
  for (const auto& e : fs::recursive_directory_iterator(run.output_dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
  // Summary CSV: header + one row per case; progress counts to N/N.
  const std::string csv = testing::ReadFileContent(run.output_dir / "summary.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), static_cast<long>(cases->size()) + 1);
  EXPECT_NE(csv.find("broken,"), std::string::npos);
  const std::string total = "[" + std::to_string(cases->size()) + "/" +
                            std::to_string(cases->size()) + "]";
  EXPECT_NE(progress.str().find(total), std::string::npos) << progress.str();
  std::ostringstream table;
  PrintBatchTable(*outcomes, table);
  EXPECT_NE(table.str().find("1 failed"), std::string::npos) << table.str();
}

TEST(RunBatchTest, ResumesAnInterruptedRun) {
  const fs::path dir = Scratch("resume");
  const fs::path sample = testing::BundledSampleDir();
  std::ostringstream list;
  for (const char* name : {"one", "two", "three"}) {
    list << name << " " << testing::CaseGeometry(sample).string() << " "
         << testing::CaseMesh(sample).string() << "\n";
  }
  WriteText(dir / "cases.txt", list.str());
  auto cases = ReadCaseList(dir / "cases.txt");
  ASSERT_TRUE(cases.ok());
  BatchRunOptions run;
  run.output_dir = dir / "out";
  // First run: only case "one" (as if the batch had been killed after it).
  auto first = RunBatch({(*cases)[0]}, InProcessSmoother(SmoothOptions{}), run, nullptr);
  ASSERT_TRUE(first.ok());
  ASSERT_EQ((*first)[0].status, Status::kOk) << (*first)[0].message;
  // Interrupted case "two": mesh written, report not (plus a stale temporary file).
  fs::create_directories(run.output_dir / "two");
  fs::copy_file(run.output_dir / "one" / "smoothed.msh", run.output_dir / "two" / "smoothed.msh");
  WriteText(run.output_dir / "two" / ".report.json.tmp-1-2", "{\"trunc");
  const auto one_time = fs::last_write_time(run.output_dir / "one" / "report.json");

  std::vector<int> calls(3, 0);
  const CaseSmoother real = InProcessSmoother(SmoothOptions{});
  CaseSmoother counting = [&](const BatchCase& c) {
    ++calls[c.index];
    return real(c);
  };
  auto second = RunBatch(*cases, counting, run, nullptr);
  ASSERT_TRUE(second.ok());
  auto by = ByName(*second);
  EXPECT_EQ(by["one"].status, Status::kDone);
  EXPECT_EQ(by["one"].failing_before, (*first)[0].failing_before);  // read back from the report
  EXPECT_EQ(by["one"].failing_after, (*first)[0].failing_after);
  EXPECT_EQ(by["two"].status, Status::kOk);
  EXPECT_EQ(by["three"].status, Status::kOk);
  EXPECT_EQ(calls, (std::vector<int>{0, 1, 1}));
  EXPECT_FALSE(fs::exists(run.output_dir / "two" / ".report.json.tmp-1-2"));  // stale temp removed
  EXPECT_EQ(fs::last_write_time(run.output_dir / "one" / "report.json"), one_time);
  EXPECT_EQ(BatchExitCode(*second), 0);
  // A third run does nothing.
  auto third = RunBatch(*cases, counting, run, nullptr);
  ASSERT_TRUE(third.ok());
  for (const auto& o : *third) EXPECT_EQ(o.status, Status::kDone) << o.name;
  EXPECT_EQ(calls, (std::vector<int>{0, 1, 1}));
}

TEST(RunBatchTest, ResumeRedoesCasesWhoseInputsOrOptionsChanged) {
  const fs::path dir = Scratch("changed");
  const fs::path sample = testing::BundledSampleDir();
  const fs::path other = testing::CaseDir("s_offset_strip");
  ASSERT_FALSE(other.empty());
  fs::copy_file(testing::CaseGeometry(sample), dir / "g.msh.gz");
  fs::copy_file(testing::CaseMesh(sample), dir / "m.msh.gz");
  WriteText(dir / "cases.txt", "kept " + testing::CaseGeometry(sample).string() + " " +
                                   testing::CaseMesh(sample).string() +
                                   "\nswapped g.msh.gz m.msh.gz\n");
  auto cases = ReadCaseList(dir / "cases.txt");
  ASSERT_TRUE(cases.ok()) << cases.status();
  BatchRunOptions run;
  run.output_dir = dir / "out";
  run.options_fingerprint = "options A";
  std::vector<int> calls(2, 0);
  const CaseSmoother real = InProcessSmoother(SmoothOptions{});
  CaseSmoother counting = [&](const BatchCase& c) {
    ++calls[c.index];
    return real(c);
  };
  auto first = RunBatch(*cases, counting, run, nullptr);
  ASSERT_TRUE(first.ok());
  for (const auto& o : *first) {
    ASSERT_EQ(o.status, Status::kOk) << o.name << ": " << o.message;
    EXPECT_EQ(o.tries, 1);
    EXPECT_EQ(o.input_hash.size(), 64u);
    EXPECT_EQ(testing::ReadFileContent(run.output_dir / o.name / "inputs.sha256"),
              o.input_hash + "\n");
  }
  // Same geometry and mesh bytes under another name: the same hash.
  EXPECT_EQ((*first)[0].input_hash, (*first)[1].input_hash);
  EXPECT_EQ(calls, (std::vector<int>{1, 1}));
  // The files of "swapped" now hold another case: only it is redone.
  fs::copy_file(testing::CaseGeometry(other), dir / "g.msh.gz",
                fs::copy_options::overwrite_existing);
  fs::copy_file(testing::CaseMesh(other), dir / "m.msh.gz", fs::copy_options::overwrite_existing);
  auto second = RunBatch(*cases, counting, run, nullptr);
  ASSERT_TRUE(second.ok());
  auto by = ByName(*second);
  EXPECT_EQ(by["kept"].status, Status::kDone);
  EXPECT_EQ(by["swapped"].status, Status::kOk) << by["swapped"].message;
  EXPECT_NE(by["swapped"].input_hash, (*first)[1].input_hash);
  EXPECT_EQ(calls, (std::vector<int>{1, 2}));
  auto swapped = ReadMeshFile(run.output_dir / "swapped" / "smoothed.msh");
  auto other_input = ReadMeshFile(testing::CaseMesh(other));
  ASSERT_TRUE(swapped.ok() && other_input.ok());
  EXPECT_EQ(swapped->NumElements(), other_input->NumElements());
  // Other options: every case is redone.
  run.options_fingerprint = "options B";
  auto third = RunBatch(*cases, counting, run, nullptr);
  ASSERT_TRUE(third.ok());
  for (const auto& o : *third) EXPECT_EQ(o.status, Status::kOk) << o.name;
  EXPECT_EQ(calls, (std::vector<int>{2, 3}));
  // A case whose outputs exist but whose inputs.sha256 is missing (written before this check
  // existed, or lost) is redone too.
  fs::remove(run.output_dir / "kept" / "inputs.sha256");
  auto fourth = RunBatch(*cases, counting, run, nullptr);
  ASSERT_TRUE(fourth.ok());
  EXPECT_EQ(ByName(*fourth)["kept"].status, Status::kOk);
  EXPECT_EQ(ByName(*fourth)["swapped"].status, Status::kDone);
  EXPECT_EQ(calls, (std::vector<int>{3, 3}));
}

}  // namespace
}  // namespace shellsmooth::cli
