// skytrack detect SEQ --detector motion|hog [--out det.txt] [--baseline-frames B]
// Detections read from the pixels (detect/detect.h, docs/detectors.md), written as the det.txt the
// tracker reads; with the sequence's gt, recall and precision per box-height band.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "app/commands.h"
#include "core/error.h"
#include "core/mot_io.h"
#include "detect/detect.h"

namespace skytrack::app {
namespace fs = std::filesystem;

void AddDetectCommand(CLI::App& app) {
  struct Args {
    std::string seq, detector = "motion", out;
    int baseline = 3;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "detect",
      "Detect targets from the pixels of a sequence (motion: moving objects with the camera's "
      "motion removed through the telemetry; hog: OpenCV's HOG people detector) into a "
      "MOTChallenge det.txt; with gt/gt.txt, print recall and precision per box height "
      "(docs/detectors.md).");
  cmd->add_option("sequence", a->seq, "sequence directory (img1/ frames; metadata.csv for motion)")
      ->required();
  cmd->add_option("--detector", a->detector, "motion (default) or hog")
      ->check(CLI::IsMember({"motion", "hog"}));
  cmd->add_option("--out", a->out, "det.txt to write (default SEQ/det/det.txt)");
  cmd->add_option("--baseline-frames", a->baseline, "motion: compare frame k with k - B and k - 2B")
      ->check(CLI::Range(1, 100));
  cmd->callback([a] {
    const fs::path seq(a->seq);
    const SequenceInfo info = ReadSequenceInfo((seq / "seqinfo.ini").string());
    std::vector<FrameMetadata> md;
    std::error_code ec;
    if (fs::exists(seq / "metadata.csv", ec)) md = ReadMetadata((seq / "metadata.csv").string());
    if (a->detector == "motion" && md.empty())
      throw InputError((seq / "metadata.csv").string(),
                       "the motion detector needs the sequence's metadata (the camera's motion)");
    detect::MotionOptions mo;
    mo.baseline_frames = a->baseline;
    detect::MotionDetector motion(mo, info.image_width_px, info.image_height_px);
    std::vector<Detection> all;
    for (int k = 1; k <= info.length_frames; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "%06d", k);
      const fs::path p = seq / info.image_dir / (std::string(name) + info.image_ext);
      const cv::Mat bgr = cv::imread(p.string(), cv::IMREAD_COLOR);
      if (bgr.empty()) throw InputError(p.string(), "missing or unreadable frame image");
      const FrameMetadata* m =
          size_t(k) <= md.size() && !IsFrameWithoutMetadata(md[size_t(k - 1)]) ? &md[size_t(k - 1)] : nullptr;
      const std::vector<Detection> d =
          a->detector == "motion" ? motion.Detect(k, bgr, m) : detect::DetectHog(k, bgr, {});
      all.insert(all.end(), d.begin(), d.end());
    }
    const std::string out = a->out.empty() ? (seq / "det" / "det.txt").string() : a->out;
    fs::create_directories(fs::path(out).parent_path(), ec);
    WriteDetections(out, all);
    std::cout << "wrote " << out << ": " << all.size() << " detections in " << info.length_frames
              << " frames (" << a->detector << ")\n";
    if (fs::exists(seq / "gt" / "gt.txt", ec)) {
      const detect::DetectionScore s =
          detect::ScoreDetections(all, ReadGroundTruth((seq / "gt" / "gt.txt").string()));
      std::printf("%-12s %8s %8s %8s %9s\n", "box height", "gt", "recall", "det", "precision");
      for (const auto& b : s.bands) {
        char band[32];
        if (std::isinf(b.max_h))
          std::snprintf(band, sizeof band, b.min_h == 0 ? "all" : ">= %.0f px", b.min_h);
        else
          std::snprintf(band, sizeof band, "[%.0f, %.0f) px", b.min_h, b.max_h);
        std::printf("%-12s %8ld %8.3f %8ld %9.3f\n", band, b.gt, b.recall(), b.det, b.precision());
      }
    }
  });
}

}  // namespace skytrack::app
