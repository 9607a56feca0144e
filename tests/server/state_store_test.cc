// server/state_store.h: the record format (every corruption is DATA_LOSS naming the file, never
// used), atomic writes, and what LoadAll does with leftovers of a crash.
#include "server/state_store.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "tests/common/test_files.h"

namespace shellsmooth::server {
namespace {
namespace fs = std::filesystem;

fs::path Scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("shellsmooth_state_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(StateRecordTest, RoundTripsFieldsWithAnyBytes) {
  const std::vector<std::string> fields = {"", "a", std::string("\0\xff\n", 3),
                                           std::string(100000, 'x')};
  auto back = DecodeRecord(EncodeRecord(fields), "r");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back, fields);
}

TEST(StateRecordTest, EveryCorruptionIsDataLossNamingTheFile) {
  const std::string good = EncodeRecord({"jobs/x", "tenant", "label"});
  std::vector<std::pair<std::string, std::string>> bad = {
      {"empty", ""},
      {"truncated", good.substr(0, good.size() - 1)},
      {"bad magic", "X" + good.substr(1)},
      {"trailing byte", good + "z"},
  };
  for (size_t at : {size_t{0}, size_t{9}, good.size() / 2, good.size() - 1}) {
    std::string flipped = good;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x01);
    bad.push_back({"flipped byte " + std::to_string(at), flipped});
  }
  for (const auto& [what, bytes] : bad) {
    auto decoded = DecodeRecord(bytes, "D/jobs/x.job");
    ASSERT_FALSE(decoded.ok()) << what;
    EXPECT_EQ(decoded.status().code(), absl::StatusCode::kDataLoss) << what;
    EXPECT_NE(decoded.status().message().find("D/jobs/x.job"), absl::string_view::npos)
        << what << ": " << decoded.status();
  }
}

TEST(StateStoreTest, SavesLoadsAndRemovesAJob) {
  const fs::path dir = Scratch("roundtrip");
  auto store = StateStore::Open(dir);
  ASSERT_TRUE(store.ok()) << store.status();
  Upload upload;
  upload.has_spec = true;
  upload.spec.set_label("lbl");
  upload.mesh.kind = UploadPayload::Kind::kFileBytes;
  upload.mesh.format = v1::FILE_FORMAT_MSH;
  upload.mesh.bytes = "mesh bytes";
  upload.mesh.content_hash = "abc";
  const StoredJob job{"jobs/inst-1", "alice", "lbl", 1234.5, v1::FILE_FORMAT_NASTRAN};
  ASSERT_TRUE((*store)->SaveJob(job, EncodeUpload(upload)).ok());
  for (const auto& e : fs::directory_iterator(dir / "jobs")) {
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();  // nothing left of the writes
  }
  std::vector<std::string> problems;
  auto loaded = (*store)->LoadAll(&problems);
  EXPECT_TRUE(problems.empty());
  ASSERT_EQ(loaded.size(), 1u);
  EXPECT_EQ(loaded[0].job.name, "jobs/inst-1");
  EXPECT_EQ(loaded[0].job.tenant, "alice");
  EXPECT_EQ(loaded[0].job.created_unix_s, 1234.5);
  EXPECT_EQ(loaded[0].job.result_format, v1::FILE_FORMAT_NASTRAN);
  EXPECT_FALSE(loaded[0].outcome.has_value());  // queued: no outcome yet
  auto input = (*store)->LoadUpload("jobs/inst-1");
  ASSERT_TRUE(input.ok()) << input.status();
  EXPECT_EQ(input->spec.label(), "lbl");
  EXPECT_EQ(input->mesh.bytes, "mesh bytes");

  StoredOutcome outcome;
  outcome.state = v1::JOB_STATE_SUCCEEDED;
  outcome.finished_unix_s = 1240;
  outcome.result = std::string("result\0bytes", 12);
  ASSERT_TRUE((*store)->SaveOutcome("jobs/inst-1", outcome).ok());
  loaded = (*store)->LoadAll(&problems);
  ASSERT_EQ(loaded.size(), 1u);
  ASSERT_TRUE(loaded[0].outcome.has_value() && loaded[0].outcome->ok());
  EXPECT_EQ((*loaded[0].outcome)->state, v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ((*loaded[0].outcome)->result, outcome.result);
  EXPECT_EQ((*loaded[0].outcome)->finished_unix_s, 1240);

  (*store)->Remove("jobs/inst-1");
  EXPECT_TRUE((*store)->LoadAll(&problems).empty());
  EXPECT_EQ((*store)->DiskBytes(), 0);
  // A job deleted while it ran ends later: its outcome is not written.
  ASSERT_TRUE((*store)->SaveOutcome("jobs/inst-1", outcome).ok());
  EXPECT_FALSE(fs::exists(dir / "jobs" / "inst-1.outcome"));
  EXPECT_EQ((*store)->DiskBytes(), 0);
  fs::remove_all(dir);
}

TEST(StateStoreTest, LoadAllCleansUpAfterACrash) {
  const fs::path dir = Scratch("crash");
  auto store = StateStore::Open(dir);
  ASSERT_TRUE(store.ok()) << store.status();
  ASSERT_TRUE((*store)
                  ->SaveJob({"jobs/a-1", "t", "", 1, v1::FILE_FORMAT_MSH}, EncodeUpload(Upload{}))
                  .ok());
  ASSERT_TRUE((*store)
                  ->SaveJob({"jobs/a-2", "t", "", 2, v1::FILE_FORMAT_MSH}, EncodeUpload(Upload{}))
                  .ok());
  WriteBytes(dir / "jobs" / "a-3.input", "an input whose job file was never written");
  WriteBytes(dir / "jobs" / "a-4.job.tmp", "a write that never reached its rename");
  WriteBytes(dir / "jobs" / "a-9.job", "not a record");
  // a-2's job file corrupt: moved aside, not loaded.
  std::string bytes = testing::ReadFileContent(dir / "jobs" / "a-2.job");
  bytes[bytes.size() / 2] ^= 0x01;
  WriteBytes(dir / "jobs" / "a-2.job", bytes);
  std::vector<std::string> problems;
  auto loaded = (*store)->LoadAll(&problems);
  ASSERT_EQ(loaded.size(), 1u);
  EXPECT_EQ(loaded[0].job.name, "jobs/a-1");
  ASSERT_EQ(problems.size(), 2u);
  for (const std::string& p : problems) EXPECT_NE(p.find("state dir: "), std::string::npos) << p;
  EXPECT_TRUE(fs::exists(dir / "jobs" / "corrupt" / "a-2.job"));
  EXPECT_TRUE(fs::exists(dir / "jobs" / "corrupt" / "a-9.job"));
  EXPECT_FALSE(fs::exists(dir / "jobs" / "a-2.input"));  // no job file left: an orphan
  EXPECT_FALSE(fs::exists(dir / "jobs" / "a-3.input"));
  EXPECT_FALSE(fs::exists(dir / "jobs" / "a-4.job.tmp"));
  EXPECT_TRUE(fs::exists(dir / "jobs" / "a-1.input"));
  // A corrupt input is DATA_LOSS naming the file.
  WriteBytes(dir / "jobs" / "a-1.input", "garbage");
  auto input = (*store)->LoadUpload("jobs/a-1");
  ASSERT_FALSE(input.ok());
  EXPECT_EQ(input.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_NE(input.status().message().find("a-1.input"), absl::string_view::npos);
  fs::remove_all(dir);
}

TEST(StateStoreTest, UnwritableDirectoryIsFailedPreconditionNamingIt) {
  const fs::path dir = Scratch("file");
  WriteBytes(dir, "a file, not a folder");
  auto store = StateStore::Open(dir);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(store.status().message().find(dir.string()), absl::string_view::npos) << store.status();
  fs::remove(dir);
}

}  // namespace
}  // namespace shellsmooth::server
