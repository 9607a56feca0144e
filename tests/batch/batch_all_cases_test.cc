// `shellsmooth batch` over every bundled case (tests/data) in-process, with a broken case in
// the list, then sharded over 3 shards into a second folder: the shards together smooth every
// case exactly once and agree with the unsharded run's failure counts.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "client/batch_command.h"
#include "tests/common/test_data.h"

namespace shellsmooth::cli {
namespace {
namespace fs = std::filesystem;
using Status = BatchCaseOutcome::Status;

TEST(BatchAllCasesTest, EveryCaseOnceBrokenCaseFailsShardsAgree) {
  const std::vector<std::string> names = testing::AllCases();
  ASSERT_FALSE(names.empty()) << "no cases under " << testing::BundledDataDir();
  const fs::path dir = fs::temp_directory_path() / ("shellsmooth_batch_all_" +
                                                    std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ostringstream list;
  for (const std::string& n : names) {
    const fs::path d = testing::CaseDir(n);
    list << n << " " << testing::CaseGeometry(d).string() << " " << testing::CaseMesh(d).string() << "\n";
  }
  list << "broken_missing " << testing::CaseGeometry(testing::CaseDir(names[0])).string()
       << " does/not/exist.msh\n";
  { std::ofstream(dir / "cases.txt") << list.str(); }
  auto cases = ReadCaseList(dir / "cases.txt");
  ASSERT_TRUE(cases.ok()) << cases.status();

  BatchRunOptions run;
  run.output_dir = dir / "all";
  run.jobs = 2;
  auto all = RunBatch(*cases, InProcessSmoother(SmoothOptions{}), run, &std::cerr);
  ASSERT_TRUE(all.ok()) << all.status();
  PrintBatchTable(*all, std::cout);
  std::map<std::string, BatchCaseOutcome> by;
  for (const auto& o : *all) by[o.name] = o;
  EXPECT_EQ(by["broken_missing"].status, Status::kFailed);
  EXPECT_NE(by["broken_missing"].message.find("exist.msh"), std::string::npos);
  for (const std::string& n : names) {
    EXPECT_EQ(by[n].status, Status::kOk) << n << ": " << by[n].message;
  }
  EXPECT_EQ(BatchExitCode(*all), 11);

  // Sharded into another folder: each case is smoothed by exactly one shard.
  std::map<std::string, int> times_seen;
  for (int s = 0; s < 3; ++s) {
    BatchRunOptions shard_run;
    shard_run.output_dir = dir / "sharded";
    shard_run.summary_name = "summary-" + std::to_string(s) + ".csv";
    auto part = RunBatch(SelectShard(*cases, s, 3), InProcessSmoother(SmoothOptions{}), shard_run,
                         nullptr);
    ASSERT_TRUE(part.ok());
    for (const auto& o : *part) {
      ++times_seen[o.name];
      EXPECT_NE(o.status, Status::kDone) << o.name << " was already done by another shard";
      EXPECT_EQ(o.status, by[o.name].status) << o.name;
      EXPECT_EQ(o.failing_after, by[o.name].failing_after) << o.name;
    }
  }
  EXPECT_EQ(times_seen.size(), cases->size());
  for (const auto& [name, n] : times_seen) EXPECT_EQ(n, 1) << name;
}

}  // namespace
}  // namespace shellsmooth::cli
