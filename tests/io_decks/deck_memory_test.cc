// Memory and time of the deck readers on hostile input: a 20 MB deck of 10 million continuation
// or data lines must fail (or finish) fast, within a small constant times its size.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>

#include "core/deck/deck_reader.h"

namespace shellsmooth::deck {
namespace {

// Resets the peak resident size of this process (Linux: clear_refs 5) and reads it back (kB).
void ResetPeak() { std::ofstream("/proc/self/clear_refs") << "5"; }
int64_t PeakKb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      int64_t kb = 0;
      in >> kb;
      return kb;
    }
  }
  return -1;
}

struct Hostile {
  const char* what;
  DeckFormat format;
  std::string head;
  std::string line;  // repeated 10 million times
  std::string tail;
  bool fails;
  int64_t lines = 10'000'000;
};

TEST(DeckMemory, TenMillionLinesStayWithinASmallMultipleOfTheInput) {
  const std::string shells =
      "GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,0.,1.,0.\nCTRIA3,1,1,1,2,3\n";
  const Hostile cases[] = {
      {"continuations without a card", DeckFormat::kNastran, "", "+\n", "", true},
      {"continuations of a GRID", DeckFormat::kNastran, "GRID,1,,0.,0.,0.\n", "+\n", "", true},
      {"continuations of an unknown card", DeckFormat::kNastran, "PSHELL  1\n", "+\n", shells,
       false},
      {"continuations of a SET1", DeckFormat::kNastran, "SET1    1       1\n", "+,1\n", shells,
       false},
      {"LS-DYNA node set lines", DeckFormat::kLsDyna, "*SET_NODE_LIST\n1\n", "1\n",
       "*NODE\n1,0.,0.,0.\n2,1.,0.,0.\n3,0.,1.,0.\n*ELEMENT_SHELL\n1,1,1,2,3,3\n", false},
      {"LS-DYNA bad node lines", DeckFormat::kLsDyna, "*NODE\n", "+\n", "", true},
      {"Abaqus node set lines", DeckFormat::kAbaqus, "*NSET, NSET=A\n", "1\n",
       "*NODE\n1,0.,0.,0.\n2,1.,0.,0.\n3,0.,1.,0.\n*ELEMENT, TYPE=S3\n1,1,2,3\n"
       "*BOUNDARY\nA, 1, 6\n",
       false},
      // References that each cover every node: merged per card, expanded once per set.
      {"Nastran THRU ranges over everything", DeckFormat::kNastran, shells,
       "SPC1,1,1,1,THRU,99999999\n", "", false, 1'000'000},
      {"Abaqus references to one set", DeckFormat::kAbaqus,
       "*NODE\n1,0.,0.,0.\n2,1.,0.,0.\n3,0.,1.,0.\n*ELEMENT, TYPE=S3\n1,1,2,3\n"
       "*NSET, NSET=A, GENERATE\n1, 3\n*NSET, NSET=B\nA\n*BOUNDARY\n",
       "B, 1, 6\n", "", false, 2'000'000},
  };
  for (const Hostile& c : cases) {
    std::string content = c.head;
    content.reserve(c.head.size() + c.lines * c.line.size() + c.tail.size());
    for (int64_t i = 0; i < c.lines; ++i) content += c.line;
    content += c.tail;
    const double input_mb = static_cast<double>(content.size()) / (1 << 20);
    ResetPeak();
    const int64_t before = PeakKb();
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<Deck> d = ReadDeck(std::move(content), "hostile", c.format, nullptr);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double peak_mb = static_cast<double>(PeakKb()) / 1024.0;
    EXPECT_EQ(d.ok(), !c.fails) << c.what << ": " << d.status();
    EXPECT_LT(peak_mb, 300.0) << c.what;
    // Beyond the input itself (held by the deck), at most 2x its size.
    EXPECT_LT(peak_mb - static_cast<double>(before) / 1024.0, 3.0 * input_mb + 16.0) << c.what;
    // Failing fast means at the first bad line; the others read every line (generous bound for
    // a loaded machine: they take about a second).
    EXPECT_LT(seconds, c.fails ? 5.0 : 30.0) << c.what;
    std::printf("%s: %.0f MB input, peak %.0f MB (%.0f MB before), %.2f s\n", c.what, input_mb,
                peak_mb, static_cast<double>(before) / 1024.0, seconds);
  }
}

}  // namespace
}  // namespace shellsmooth::deck
