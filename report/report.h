#pragma once
// `skytrack report DIR`: one self-contained HTML page (inline CSS, SVG, a small script and the
// overlay frames as JPEG data URIs; nothing fetched) for a run folder (`skytrack run`, its
// run.json) or a sweep folder (`skytrack sweep`, its summary.json). Layout: docs/report.md.
#include <string>

#include <nlohmann/json.hpp>

#include "report/overlay.h"

namespace skytrack::report {

struct ReportOptions {
  OverlayOptions overlay;
  bool overlay_enabled = true;  // false: no player (a smaller page)
};

enum class FolderKind { kRun, kSweep };

// A run folder has run.json (complete), a sweep folder summary.json (merged). Anything else is an
// InputError naming the folder and what is missing.
FolderKind DetectFolder(const std::string& dir);

// The page of a run folder: scores.json (the score table, per class; EAO curves; the per-event
// scorecard by kind and bin, with charts), sequence/ (events.csv, gt) and tracks/NAME.txt (the
// overlay player). Throws InputError for missing or malformed files.
std::string BuildRunReport(const std::string& run_dir, const ReportOptions& options);

// The page of a sweep folder: summary.json (mean and spread per configuration, per parameter bin
// charts), search.json when present (the breaking points), the failed samples.
std::string BuildSweepReport(const std::string& sweep_dir, const ReportOptions& options);

// The HTML page from already read parts (what the two above call; unit-tested directly).
// `frames` may be empty (no player).
std::string RunReportHtml(const nlohmann::json& scores, const std::vector<EventRecord>& events,
                          const std::vector<OverlayFrame>& frames, const std::string& title);
std::string SweepReportHtml(const nlohmann::json& summary, const nlohmann::json* search,
                            const std::string& title);

}  // namespace skytrack::report
