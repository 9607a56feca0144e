// `shellsmooth smooth --report-html` (in-process and --server) and the pages of `shellsmooth
// batch` (summary.html, OUT/NAME/report.html), through the real binaries on the bundled sample:
// the page written is the writer's page of the JSON report written beside it, well-formed for
// Python's html.parser, and every number on it is the JSON's.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "client/html_report.h"
#include "client/svg_plot.h"
#include "proto/convert/json.h"
#include "shellsmooth/v1/smoothing.pb.h"
#include "tests/batch/batch_e2e_support.h"
#include "tests/client/cli_runner.h"
#include "tests/client/html_checks.h"
#include "tests/common/test_data.h"

namespace shellsmooth::testing {
namespace {
namespace fs = std::filesystem;

class CliHtmlReport : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = fs::temp_directory_path() / ("shellsmooth_cli_html_" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  void TearDown() override { fs::remove_all(scratch_); }

  std::string Path(const std::string& file) const { return (scratch_ / file).string(); }
  std::string Geometry() const { return CaseGeometry(BundledSampleDir()).string(); }
  std::string Mesh() const { return CaseMesh(BundledSampleDir()).string(); }

  // `smooth --stage both` with --report NAME.json --report-html NAME.html and `extra` flags.
  CliResult Smooth(const std::string& name, const std::string& extra) {
    return RunCli("smooth -q --stage both --geometry '" + Geometry() + "' --mesh '" + Mesh() +
                      "' -o '" + Path(name + ".msh") + "' --report '" + Path(name + ".json") +
                      "' --report-html '" + Path(name + ".html") + "' " + extra,
                  scratch_);
  }

  // The page must be the writer's page of the JSON report beside it (so it shows exactly that
  // report), pass the markup checks and agree with the JSON number by number.
  void ExpectPageOfJson(const fs::path& html_path, const fs::path& json_path,
                        const cli::HtmlReportContext& context) {
    const std::string html = ReadFileContent(html_path), json = ReadFileContent(json_path);
    ASSERT_FALSE(html.empty()) << html_path;
    v1::SmoothingReport report;
    ASSERT_TRUE(FromJson(json, &report).ok()) << json_path;
    EXPECT_EQ(html, cli::SmoothingReportHtml(report, context)) << html_path;
    EXPECT_EQ(CheckMarkup(html), "") << html_path;
    int checked = 0;
    EXPECT_EQ(CheckAgainstJson(html, json, &checked), "") << html_path;
    EXPECT_GT(checked, 300);
    for (const std::string key : {"timings.t_total", "before.metrics.taper.failing",
                                  "after.metrics.taper.failing", "after.inverted"}) {
      EXPECT_NE(html.find("data-key=\"" + key + "\""), std::string::npos) << key;
    }
    const std::string python = PythonHtmlCheck(html_path);
    if (python.rfind("skip", 0) == 0) {
      std::cerr << python << "\n";
    } else {
      EXPECT_EQ(python, "") << html_path;
    }
  }

  fs::path scratch_;
};

TEST_F(CliHtmlReport, SmoothWritesThePageOfItsReport) {
  const CliResult r = Smooth("local", "");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  cli::HtmlReportContext context;
  context.title = Mesh();
  context.inputs = {{"geometry", Geometry()}, {"mesh", Mesh()}, {"output", Path("local.msh")}};
  ExpectPageOfJson(scratch_ / "local.html", scratch_ / "local.json", context);
  // No temporary file left beside it.
  for (const auto& entry : fs::directory_iterator(scratch_)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST_F(CliHtmlReport, HelpNamesTheFlag) {
  const CliResult r = RunCli("smooth --help", scratch_);
  EXPECT_NE(r.out.find("--report-html"), std::string::npos) << r.out;
}

TEST_F(CliHtmlReport, UnwritablePageIsAnErrorNamingIt) {
  const CliResult r =
      RunCli("smooth -q --geometry '" + Geometry() + "' --mesh '" + Mesh() + "' -o '" +
                 Path("x.msh") + "' --report-html /nonexistent-dir/r.html",
             scratch_);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("/nonexistent-dir/r.html"), std::string::npos) << r.err;
}

TEST_F(CliHtmlReport, ServerModeWritesThePageOfTheServersReport) {
  ServerProcess server;
  const std::string started = server.Start(scratch_);
  ASSERT_EQ(started, "");
  const CliResult r = Smooth("remote", "--server " + server.address());
  ASSERT_EQ(r.exit_code, 0) << r.err << server.stderr_text();
  cli::HtmlReportContext context;
  context.title = Mesh();
  context.inputs = {{"geometry", Geometry()},
                    {"mesh", Mesh()},
                    {"output", Path("remote.msh")},
                    {"server", server.address()}};
  ExpectPageOfJson(scratch_ / "remote.html", scratch_ / "remote.json", context);
}

TEST_F(CliHtmlReport, BatchWritesCasePagesAndASummaryPage) {
  // A case name with markup and URL specials (no '/', no space, no '#': the list's syntax).
  const std::string evil = "<b>x&amp;\"q'%?";
  std::ofstream(scratch_ / "cases.txt")
      << evil << " " << Geometry() << " " << Mesh() << "\n"
      << "plain " << Geometry() << " " << Mesh() << "\n"
      << "broken " << Geometry() << " " << Path("missing.msh") << "\n";
  const CliResult r = RunCli(
      "batch --list '" + Path("cases.txt") + "' --output-dir '" + Path("out") + "'", scratch_);
  ASSERT_EQ(r.exit_code, 11) << r.err;  // one failed case
  const fs::path out = scratch_ / "out";
  for (const std::string& name : {evil, std::string("plain")}) {
    cli::HtmlReportContext context;
    context.title = name;
    context.inputs = {{"geometry", Geometry()}, {"mesh", Mesh()}};
    ExpectPageOfJson(out / name / "report.html", out / name / "report.json", context);
  }
  EXPECT_FALSE(fs::exists(out / "broken" / "report.html"));

  const std::string html = ReadFileContent(out / "summary.html");
  EXPECT_EQ(CheckMarkup(html), "");
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  const std::string python = PythonHtmlCheck(out / "summary.html");
  if (python.rfind("skip", 0) != 0) {
    EXPECT_EQ(python, "");
  }
  // Each CSV row's case, status and counts are in the page's row of that case, in order.
  const auto rows = ReadSummaryRows(out / "summary.csv");
  ASSERT_EQ(rows.size(), 3u);
  size_t at = 0;
  for (const auto& row : rows) {
    const std::string& name = row[0];  // the CSV field unquoted
    at = html.find("<td data-col=\"case\">" + cli::svg::Escape(name) + "</td>", at);
    ASSERT_NE(at, std::string::npos) << name;
    const std::string tr = html.substr(at, html.find("</tr>", at) - at);
    EXPECT_NE(tr.find("data-col=\"status\">" + row[4] + "<"), std::string::npos) << tr;
    for (const auto& [col, value] :
         {std::pair{"failing_before", row[2]}, std::pair{"failing_after", row[3]}}) {
      if (value == "-1") {
        EXPECT_NE(tr.find(std::string("data-col=\"") + col + "\">–<"), std::string::npos) << tr;
      } else {
        EXPECT_NE(tr.find(std::string("data-col=\"") + col + "\" data-value=\"" + value + "\""),
                  std::string::npos)
            << tr;
      }
    }
    // The link (ok cases) leads to the case's page once percent-decoded.
    const size_t href = tr.find("href=\"");
    if (row[4] == "ok") {
      ASSERT_NE(href, std::string::npos) << tr;
      std::string link = Unescape(tr.substr(href + 6, tr.find('"', href + 6) - href - 6));
      std::string decoded;
      for (size_t i = 0; i < link.size(); ++i) {
        if (link[i] == '%') {
          decoded += static_cast<char>(std::stoi(link.substr(i + 1, 2), nullptr, 16));
          i += 2;
        } else {
          decoded += link[i];
        }
      }
      EXPECT_EQ(decoded, name + "/report.html");
      EXPECT_TRUE(fs::exists(out / decoded)) << decoded;
    } else {
      EXPECT_EQ(href, std::string::npos) << tr;
    }
  }
  EXPECT_NE(html.find("id=\"total-cases\" data-value=\"3\""), std::string::npos);

  // Rerun: both finished cases are "done", their pages still linked.
  const CliResult again = RunCli(
      "batch --list '" + Path("cases.txt") + "' --output-dir '" + Path("out") + "'", scratch_);
  ASSERT_EQ(again.exit_code, 11) << again.err;
  const std::string html2 = ReadFileContent(out / "summary.html");
  EXPECT_EQ(CheckMarkup(html2), "");
  EXPECT_NE(html2.find("2 done"), std::string::npos);
  size_t links = 0;
  for (size_t p = html2.find("<a href="); p != std::string::npos;
       p = html2.find("<a href=", p + 1)) {
    ++links;
  }
  EXPECT_EQ(links, 2u);
}

}  // namespace
}  // namespace shellsmooth::testing
