// Progress on stderr: a bar rewritten in place on a terminal, a line per tenth in a log, nothing
// when quiet.
#include "core/progress.h"

#include <cstdio>
#include <string>

#include <gtest/gtest.h>

namespace skytrack {
namespace {

// Everything `run` writes through a Progress into a temporary file.
template <class F>
std::string Captured(F run) {
  std::FILE* f = std::tmpfile();
  run(f);
  std::fflush(f);
  std::rewind(f);
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  std::fclose(f);
  return text;
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Progress, LinesSaysEachTenthOnceAndTheEndOnce) {
  const std::string text = Captured([](std::FILE* f) {
    Progress p("simulate", "frames", ProgressStyle::kLines, f);
    for (int k = 1; k <= 124; ++k) p.Update(k, 124);
    p.Update(124, 124);  // said again: still once
  });
  EXPECT_EQ(Count(text, "\n"), 10u) << text;  // 10 %, 20 %, ..., 90 %, then the end
  EXPECT_EQ(Count(text, "\r"), 0u);
  EXPECT_NE(text.find("simulate: 13/124 frames (10 %), "), std::string::npos) << text;
  EXPECT_NE(text.find(" left\n"), std::string::npos) << text;
  EXPECT_NE(text.find("simulate: 124/124 frames (100 %) in "), std::string::npos) << text;
}

TEST(Progress, TerminalRewritesOneLineAndEndsIt) {
  const std::string text = Captured([](std::FILE* f) {
    Progress p("dataset", "sequences", ProgressStyle::kTerminal, f);
    for (int k = 1; k <= 4; ++k) p.Update(k, 4, "loss 1.5");
  });
  EXPECT_EQ(Count(text, "\r"), 4u);
  EXPECT_EQ(Count(text, "\n"), 1u);
  EXPECT_EQ(text.back(), '\n');
  EXPECT_NE(text.find("dataset [##########----------] 2/4 sequences  50 %"), std::string::npos) << text;
  EXPECT_NE(text.find("loss 1.5"), std::string::npos);
}

TEST(Progress, QuietWritesNothing) {
  const std::string text = Captured([](std::FILE* f) {
    Progress p("train", "steps", ProgressStyle::kQuiet, f);
    for (int k = 1; k <= 10; ++k) p.Update(k, 10);
  });
  EXPECT_TRUE(text.empty()) << text;
  EXPECT_EQ(ProgressStyleFor(true), ProgressStyle::kQuiet);
}

TEST(Progress, DurationsReadAsAPersonWouldSayThem) {
  EXPECT_EQ(FormatDuration(12.4), "12 s");
  EXPECT_EQ(FormatDuration(185), "3 min 05 s");
  EXPECT_EQ(FormatDuration(7300), "2 h 01 min");
  EXPECT_EQ(FormatDuration(-1), "0 s");
}

}  // namespace
}  // namespace skytrack
