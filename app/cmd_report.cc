// skytrack report RUN_OR_SWEEP_DIR [--out FILE.html]: one self-contained HTML page of a run
// folder (scores, EAO curves, per-event scorecard, overlay player) or a sweep folder (summary per
// configuration, per parameter bin, breaking points). docs/report.md.
#include <filesystem>
#include <iostream>

#include "app/commands.h"
#include "core/file_io.h"
#include "report/report.h"

namespace skytrack::app {
namespace {

struct ReportArgs {
  std::string dir;
  std::string out;  // "": DIR/report.html
  bool no_overlay = false;
  report::ReportOptions options;
};

void ReportCommand(ReportArgs a) {
  a.options.overlay_enabled = !a.no_overlay;
  const report::FolderKind kind = report::DetectFolder(a.dir);
  const std::string html = kind == report::FolderKind::kRun
                               ? report::BuildRunReport(a.dir, a.options)
                               : report::BuildSweepReport(a.dir, a.options);
  const std::string out =
      a.out.empty() ? (std::filesystem::path(a.dir) / "report.html").string() : a.out;
  WriteFileAtomically(out, html);
  std::cout << "wrote " << out << " (" << (html.size() + 512) / 1024 << " KiB)\n";
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "report", "Write one self-contained HTML page (opens offline) of a run folder (score table "
                "per configuration and class, EAO curves, per-event scorecard with charts, an "
                "overlay player of truth and every configuration's boxes) or of a sweep folder "
                "(mean and spread per configuration, per parameter bin, breaking points)");
  cmd->add_option("dir", args->dir, "A run folder (skytrack run --out) or a sweep folder "
                                    "(skytrack sweep --out)")
      ->required();
  cmd->add_option("--out", args->out, "The HTML file (default DIR/report.html)");
  cmd->add_flag("--no-overlay", args->no_overlay, "Run folder: leave the overlay player out");
  cmd->add_option("--max-frames", args->options.overlay.max_frames,
                  "Overlay: at most this many frames (every k-th frame)")
      ->check(IntegerIn(1, 100000))
      ->capture_default_str();
  cmd->add_option("--tile-width", args->options.overlay.tile_width_px,
                  "Overlay: width of each tile in px (images are scaled down, never up)")
      ->check(IntegerIn(64, 4096))
      ->capture_default_str();
  cmd->add_option("--jpeg-quality", args->options.overlay.jpeg_quality,
                  "Overlay: JPEG quality of the frames")
      ->check(IntegerIn(1, 100))
      ->capture_default_str();
  cmd->callback([args] { ReportCommand(*args); });
}

}  // namespace skytrack::app
