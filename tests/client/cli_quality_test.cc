// `shellsmooth quality … --json` against the docs/report.md contract and the bundled cases.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "google/protobuf/util/message_differencer.h"
#include "proto/convert/json.h"
#include "shellsmooth/v1/quality.pb.h"
#include "tests/client/cli_runner.h"
#include "tests/common/gzip_bomb.h"
#include "tests/common/test_data.h"
#include "tests/common/test_files.h"

namespace shellsmooth::testing {
namespace {

class CliQuality : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("shellsmooth_cli_quality_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  v1::QualityReport RunJson(const std::string& args) {
    const CliResult r = RunCli("quality " + args + " --json", dir_);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    v1::QualityReport report;
    // Strict parse: an unknown field would fail, so the output is exactly the schema.
    EXPECT_TRUE(FromJson(r.out, &report).ok()) << r.out;
    last_json_ = r.out;
    return report;
  }

  std::filesystem::path dir_;
  std::string last_json_;
};

constexpr const char* kMetricNames[] = {"distortion", "taper",           "skew",
                                        "warp",       "min_angle",       "max_angle",
                                        "aspect_ratio", "scaled_jacobian", "min_edge_length"};

TEST_F(CliQuality, JsonSchemaOnBundledSample) {
  const auto sample = BundledSampleDir();
  const v1::QualityReport without =
      RunJson("'" + testing::CaseMesh(sample).string() + "'");
  EXPECT_EQ(without.elements(), 121);
  EXPECT_EQ(without.quads(), 95);
  EXPECT_EQ(without.triangles(), 26);
  EXPECT_FALSE(without.has_inverted()) << "inverted must be absent without the geometry";
  EXPECT_EQ(last_json_.find("\"inverted\""), std::string::npos) << last_json_;
  for (const char* name : kMetricNames) {
    ASSERT_TRUE(without.metrics().contains(name)) << name;
    const v1::MetricSummary& m = without.metrics().at(name);
    // Every field printed, zeros included.
    for (const char* field : {"count", "min", "max", "mean", "threshold", "failing"}) {
      EXPECT_NE(last_json_.find(std::string("\"") + field + "\""), std::string::npos) << field;
    }
    EXPECT_LE(m.min(), m.mean());
    EXPECT_LE(m.mean(), m.max());
  }
  EXPECT_EQ(without.metrics().at("taper").count(), 95);
  EXPECT_EQ(without.metrics().at("distortion").count(), 121);
  EXPECT_DOUBLE_EQ(without.metrics().at("taper").threshold(), 0.5);
  EXPECT_DOUBLE_EQ(without.metrics().at("min_angle").threshold(), 30);
  EXPECT_DOUBLE_EQ(without.metrics().at("max_angle").threshold(), 150);
  EXPECT_EQ(last_json_.find("nan"), std::string::npos);
  EXPECT_EQ(last_json_.find("Infinity"), std::string::npos);

  const v1::QualityReport with = RunJson("'" + testing::CaseMesh(sample).string() +
                                         "' --geometry '" + testing::CaseGeometry(sample).string() +
                                         "'");
  ASSERT_TRUE(with.has_inverted());
  EXPECT_EQ(with.inverted(), 0);  // the data README: no case has an inverted element
}

TEST_F(CliQuality, ThresholdOverrideIsShownAndApplied) {
  const auto mesh = testing::CaseMesh(BundledSampleDir());
  const v1::QualityReport base = RunJson("'" + mesh.string() + "'");
  const v1::QualityReport strict =
      RunJson("'" + mesh.string() + "' --threshold taper=0.1 --threshold min_angle=45");
  EXPECT_DOUBLE_EQ(strict.metrics().at("taper").threshold(), 0.1);
  EXPECT_DOUBLE_EQ(strict.metrics().at("min_angle").threshold(), 45);
  EXPECT_GE(strict.metrics().at("taper").failing(), base.metrics().at("taper").failing());
  EXPECT_GT(strict.metrics().at("taper").failing(), 0);
}

TEST_F(CliQuality, TableIsReadable) {
  const auto sample = BundledSampleDir();
  const CliResult r = RunCli("quality '" + testing::CaseMesh(sample).string() + "' --geometry '" +
                                 testing::CaseGeometry(sample).string() + "'",
                             dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : kMetricNames) EXPECT_NE(r.out.find(name), std::string::npos) << name;
  EXPECT_NE(r.out.find("inverted: 0"), std::string::npos) << r.out;
}

// Every bundled case: counts match case.json, nothing inverted, and the taper failures are
// close to the generator's own count (its definitions may differ slightly on warped quads).
TEST_F(CliQuality, EveryBundledCase) {
  const auto cases = AllCases();
  ASSERT_FALSE(cases.empty()) << "no cases under " << testing::BundledDataDir();
  for (const std::string& name : cases) {
    SCOPED_TRACE(name);
    const auto dir = testing::CaseDir(name);
    const v1::QualityReport r = RunJson("'" + testing::CaseMesh(dir).string() + "' --geometry '" +
                                        testing::CaseGeometry(dir).string() + "'");
    const std::string json = testing::ReadFileContent(dir / "case.json");
    auto count = [&](const std::string& key) {
      const size_t at = json.find("\"" + key + "\":");
      EXPECT_NE(at, std::string::npos) << key;
      return std::stol(json.substr(json.find(':', at) + 1));
    };
    EXPECT_EQ(r.quads(), count("quads"));
    EXPECT_EQ(r.triangles(), count("tris"));
    EXPECT_EQ(r.inverted(), 0);
    const long taper_failing = count("quads_taper_above_0.5");
    EXPECT_NEAR(r.metrics().at("taper").failing(), taper_failing, 0.05 * taper_failing + 3);
  }
}

// Compressed input is read transparently: the report of the bundled .msh.gz files equals the
// report of the same files inflated (under names without .gz, and under a .msh name holding
// gzip bytes: the magic number decides, not the name).
TEST_F(CliQuality, GzipInputGivesTheSameReport) {
  const auto dir = CaseDir("casting_ribs_large");
  ASSERT_FALSE(dir.empty());
  const auto plain_mesh = dir_ / "mesh.msh", plain_geometry = dir_ / "geometry.msh";
  std::ofstream(plain_mesh, std::ios::binary) << ReadFileContent(CaseMesh(dir));
  std::ofstream(plain_geometry, std::ios::binary) << ReadFileContent(CaseGeometry(dir));
  const auto disguised = dir_ / "disguised.msh";
  std::filesystem::copy_file(CaseMesh(dir), disguised);
  const v1::QualityReport compressed =
      RunJson("'" + CaseMesh(dir).string() + "' --geometry '" + CaseGeometry(dir).string() + "'");
  const v1::QualityReport plain =
      RunJson("'" + plain_mesh.string() + "' --geometry '" + plain_geometry.string() + "'");
  const v1::QualityReport disguised_report =
      RunJson("'" + disguised.string() + "' --geometry '" + plain_geometry.string() + "'");
  // Equal messages (the JSON map order is not fixed).
  EXPECT_EQ(compressed.SerializeAsString().size(), plain.SerializeAsString().size());
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(compressed, plain));
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(compressed, disguised_report));
  EXPECT_EQ(compressed.quads(), 42943);
}

// A gzip bomb (10 MiB that claim 10 GiB) is refused as bad input, naming the file, quickly and
// without the memory the claim would need. Time is the CLI's CPU time (user + system), which a
// loaded machine does not inflate.
TEST_F(CliQuality, GzipBombIsRefusedQuicklyInLittleMemory) {
  const auto bomb = dir_ / "bomb.msh.gz";
  std::ofstream(bomb, std::ios::binary) << GzipZeroBomb(10 * 1024);
  const CliResult r = RunCli("quality '" + bomb.string() + "'", dir_);
  rusage children{};
  getrusage(RUSAGE_CHILDREN, &children);
  const auto seconds = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find(bomb.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("gzip bomb"), std::string::npos) << r.err;
  EXPECT_LT(seconds(children.ru_utime) + seconds(children.ru_stime), 0.5);
  EXPECT_LT(children.ru_maxrss, 100 * 1024) << "peak RSS KiB of the CLI";
}

}  // namespace
}  // namespace shellsmooth::testing
