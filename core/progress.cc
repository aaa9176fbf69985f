#include "core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace skytrack {

ProgressStyle ProgressStyleFor(bool quiet) {
  if (quiet) return ProgressStyle::kQuiet;
  return isatty(fileno(stderr)) != 0 ? ProgressStyle::kTerminal : ProgressStyle::kLines;
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) seconds = 0;
  const long s = std::lround(seconds);
  char buf[64];
  if (s < 60) std::snprintf(buf, sizeof buf, "%ld s", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%ld min %02ld s", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%ld h %02ld min", s / 3600, (s % 3600) / 60);
  return buf;
}

Progress::Progress(std::string label, std::string unit, ProgressStyle style, std::FILE* out)
    : label_(std::move(label)), unit_(std::move(unit)), style_(style), out_(out),
      start_(std::chrono::steady_clock::now()) {}

void Progress::Update(long done, long total, const std::string& extra) {
  if (style_ == ProgressStyle::kQuiet || total <= 0) return;
  done = std::clamp(done, 0L, total);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double left = done > 0 ? elapsed / double(done) * double(total - done) : 0;
  const int percent = static_cast<int>(100 * done / total);
  const std::string tail = extra.empty() ? "" : "  " + extra;
  if (style_ == ProgressStyle::kTerminal) {
    constexpr int kWidth = 20;
    const int filled = static_cast<int>(kWidth * done / total);
    std::string bar(size_t(filled), '#');
    bar.append(size_t(kWidth - filled), '-');
    std::fprintf(out_, "\r%s [%s] %ld/%ld %s  %d %%  %s%s   ", label_.c_str(), bar.c_str(), done,
                 total, unit_.c_str(), percent,
                 done == total ? ("in " + FormatDuration(elapsed)).c_str()
                               : (FormatDuration(left) + " left").c_str(),
                 tail.c_str());
    if (done == total) std::fputc('\n', out_);
  } else {
    const int tenth = static_cast<int>(10 * done / total);
    if (tenth <= last_tenth_ && done != total) return;
    if (done == total && last_tenth_ > 10) return;  // the end is said once
    last_tenth_ = done == total ? 11 : tenth;
    if (done == total)
      std::fprintf(out_, "%s: %ld/%ld %s (100 %%) in %s%s\n", label_.c_str(), done, total,
                   unit_.c_str(), FormatDuration(elapsed).c_str(), tail.c_str());
    else
      std::fprintf(out_, "%s: %ld/%ld %s (%d %%), %s left%s\n", label_.c_str(), done, total,
                   unit_.c_str(), percent, FormatDuration(left).c_str(), tail.c_str());
  }
  std::fflush(out_);
}

}  // namespace skytrack
