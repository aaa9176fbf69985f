#pragma once
// Detectors that read the pixels (docs/detectors.md): what turns a recording without truth into
// the det.txt the tracker reads.
//
// motion: moving-object detection with the camera's own motion removed from the telemetry.
//   For frame k and an earlier frame j (k - baseline_frames, and k - 2 baseline_frames), the
//   ground-plane homography from frame j's pixels to frame k's follows from the two frames'
//   metadata cameras (geometry/metadata.h: the image corners of frame k through its camera onto
//   the horizontal plane at the frame centre's height, projected into frame j); frame j is warped
//   into frame k's view, the residual shift refined on the image (phase correlation of the two
//   grey images), and the absolute difference taken. The AND of the two differences (against
//   frame k - b and k - 2b) keeps where something is now and was neither b nor 2b frames ago:
//   a mover at its current position, without its ghosts. Threshold: `threshold_sigmas` robust
//   standard deviations (1.4826 MAD) of the difference over the frame, at least
//   `min_threshold`; then a closing, connected components, boxes of `min_area_px` and more.
//   Confidence: 1 - exp(-mean excess / threshold). Frames without an earlier frame pair or
//   without metadata give no detections.
// hog: OpenCV's HOG people detector (Dalal and Triggs, the default 64 x 128 people SVM) on the
//   frame, for people at least ~96 px tall; confidence from the SVM score through a logistic.
#include <deque>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/types.h"

namespace skytrack::detect {

struct MotionOptions {
  int baseline_frames = 3;       // the earlier frames compared: k - b and k - 2b
  double threshold_sigmas = 4;   // robust sigmas of the frame's difference
  double min_threshold = 12;     // grey levels
  int min_area_px = 12;          // smallest blob
  double max_area_fraction = 0.05;  // larger blobs (a misregistered edge) are dropped
};

class MotionDetector {
 public:
  MotionDetector(MotionOptions options, int width_px, int height_px);
  // The frame's detections (class 1, frame number as given); `md` null: none (and the frame is
  // not kept as a reference).
  std::vector<Detection> Detect(int frame, const cv::Mat& bgr, const FrameMetadata* md);

 private:
  struct Past {
    int frame;
    cv::Mat grey;
    FrameMetadata md;
  };
  MotionOptions options_;
  int width_px_, height_px_;
  std::deque<Past> past_;
};

struct HogOptions {
  double hit_threshold = 0;      // SVM margin
  double scale = 1.05;
  int min_height_px = 96;        // the frame is upscaled so that this height fits the 128 px window
};

std::vector<Detection> DetectHog(int frame, const cv::Mat& bgr, const HogOptions& options);

// How a detection list compares to the truth: per box-height band, recall (gt boxes matched at
// IoU >= iou) and precision (detections matched), greedy one-to-one by IoU per frame.
struct DetectionScore {
  struct Band {
    double min_h = 0, max_h = 0;
    long gt = 0, gt_matched = 0, det = 0, det_matched = 0;
    double recall() const { return gt ? double(gt_matched) / gt : 0; }
    double precision() const { return det ? double(det_matched) / det : 0; }
  };
  std::vector<Band> bands;  // [0, 15), [15, 30), [30, 60), [60, inf) px, then all
};
DetectionScore ScoreDetections(const std::vector<Detection>& det,
                               const std::vector<GroundTruthBox>& gt, double iou = 0.3,
                               bool moving_only = false);

}  // namespace skytrack::detect
