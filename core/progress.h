#pragma once
// Progress of long work on stderr (simulate, run, dataset, train), in one of three styles:
//   kTerminal  one line rewritten in place:  "simulate [########------------] 50/124 frames  40 %  31 s left"
//   kLines     a plain line per tenth of the work and at the end, for logs:
//              "simulate: 50/124 frames (40 %), 31 s left" ... "simulate: 124/124 frames (100 %) in 52 s"
//   kQuiet     nothing (--quiet)
// Time left is the elapsed time per unit so far times the units left.
#include <chrono>
#include <cstdio>
#include <string>

namespace skytrack {

enum class ProgressStyle { kTerminal, kLines, kQuiet };

// kQuiet when quiet, else kTerminal when stderr is a terminal, else kLines.
ProgressStyle ProgressStyleFor(bool quiet);

class Progress {
 public:
  // label: what runs ("simulate", "track mht-ekf"); unit: what is counted ("frames").
  Progress(std::string label, std::string unit, ProgressStyle style, std::FILE* out = stderr);
  // `done` of `total` units are done (1 <= done <= total); `extra` is appended ("loss 2.51").
  void Update(long done, long total, const std::string& extra = "");
  ProgressStyle style() const { return style_; }

 private:
  std::string label_, unit_;
  ProgressStyle style_;
  std::FILE* out_;
  std::chrono::steady_clock::time_point start_;
  int last_tenth_ = 0;
};

// "12 s", "3 min 05 s", "2 h 01 min".
std::string FormatDuration(double seconds);

}  // namespace skytrack
