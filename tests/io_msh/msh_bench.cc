// Times ReadMsh / WriteMshToString on MSH files (default: casting_ribs_large/geometry.msh of
// tests/data). Usage: msh_bench [file.msh ...] [--repeat N]. Not a test.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/io/msh_reader.h"
#include "core/io/msh_writer.h"
#include "tests/common/test_data.h"

namespace {

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

int Bench(const std::string& path, int repeat) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "cannot open %s\n", path.c_str());
    return 1;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string content = buffer.str();
  double best_read = 1e30, best_write = 1e30, best_write_bin = 1e30, best_read_bin = 1e30;
  size_t nodes = 0, elements = 0;
  for (int r = 0; r < repeat; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    auto doc = shellsmooth::ReadMsh(content, path);
    auto t1 = std::chrono::steady_clock::now();
    if (!doc.ok()) {
      std::fprintf(stderr, "%s\n", std::string(doc.status().message()).c_str());
      return 1;
    }
    nodes = 0;
    elements = 0;
    for (const auto& b : doc->node_blocks) nodes += b.tags.size();
    for (const auto& b : doc->element_blocks) elements += b.tags.size();
    auto image = shellsmooth::WriteMshToString(*doc);
    auto t2 = std::chrono::steady_clock::now();
    auto binary = shellsmooth::WriteMshToString(*doc, {.binary = true});
    auto t3 = std::chrono::steady_clock::now();
    auto doc_bin = shellsmooth::ReadMsh(*binary, path);
    auto t4 = std::chrono::steady_clock::now();
    if (!image.ok() || !binary.ok() || !doc_bin.ok()) {
      std::fprintf(stderr, "write / binary read failed\n");
      return 1;
    }
    best_read = std::min(best_read, Seconds(t0, t1));
    best_write = std::min(best_write, Seconds(t1, t2));
    best_write_bin = std::min(best_write_bin, Seconds(t2, t3));
    best_read_bin = std::min(best_read_bin, Seconds(t3, t4));
  }
  std::printf(
      "%s: %.1f MB, %zu nodes, %zu elements: read ASCII %.3f s (%.0f MB/s), write ASCII "
      "%.3f s, write binary %.3f s, read binary %.3f s (best of %d)\n",
      path.c_str(), static_cast<double>(content.size()) / 1e6, nodes, elements, best_read,
      static_cast<double>(content.size()) / 1e6 / best_read, best_write, best_write_bin,
      best_read_bin, repeat);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  int repeat = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else {
      files.push_back(arg);
    }
  }
  if (files.empty()) {
    files.push_back(
        shellsmooth::testing::CaseGeometry(shellsmooth::testing::CaseDir("casting_ribs_large"))
            .string());
  }
  int rc = 0;
  for (const std::string& f : files) rc |= Bench(f, repeat);
  return rc;
}
