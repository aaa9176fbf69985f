#pragma once
// Scripted image effects over frame ranges (scenario events, docs/scenarios.md "events"),
// applied to a rendered 8-bit RGB frame in this order -- scene light, then optics/motion, then
// the sensor:
//   illumination: I' = I * gain * tint[c]            (per channel, saturating)
//   motion_blur:  I' = I (*) k, k a normalised line of blur_px pixels at blur_angle_deg
//                 (image x right, angle counter-clockwise as seen on screen), cv::filter2D
//   sensor_noise: I' = I + round(N(0, noise_sigma^2)) per pixel and channel. Fast and exact
//                 enough: a 16-bit uniform from xoshiro256** (seeded by one draw of the run's
//                 generator per frame) indexes a 65536-entry table of normal quantiles
//                 sigma * Phi^-1((u + 0.5) / 65536) (Acklam's inverse-CDF approximation,
//                 relative error < 1.2e-9), four samples per 64-bit draw.
// Events of one kind that overlap compose (gains multiply, blurs apply in turn, noises add).
#include <opencv2/core.hpp>
#include <vector>

#include "scenario/scenario.h"
#include "sim/pipeline/random.h"

namespace skytrack::sim::pipeline {

class ImageEffects final {
 public:
  // Keeps the illumination, motion-blur and sensor-noise events; builds the noise tables.
  explicit ImageEffects(const std::vector<scenario::EventSpec>& events);
  // True when any effect covers `frame`.
  bool Covers(int frame) const;
  // Applies the effects covering `frame` to `rgb` (CV_8UC3, RGB order). Draws one value from
  // `rng` per noise event applied, none otherwise.
  void Apply(int frame, cv::Mat* rgb, Rng& rng) const;

 private:
  struct Noise {
    int first_frame, last_frame;
    std::vector<int16_t> table;  // 65536 rounded normal quantiles
  };
  std::vector<scenario::EventSpec> events_;
  std::vector<Noise> noise_;
};

// Standard normal quantile Phi^-1(p), p in (0, 1) (P. J. Acklam's rational approximation).
double NormalQuantile(double p);

// The normalised line kernel of a motion blur (CV_32F, odd square size >= 1).
cv::Mat MotionBlurKernel(double blur_px, double angle_deg);

}  // namespace skytrack::sim::pipeline
