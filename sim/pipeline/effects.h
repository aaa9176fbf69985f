#pragma once
// Scripted image effects over frame ranges (scenario events; issue 3 point 5), applied to a
// rendered 8-bit RGB frame in this order -- scene light, then optics/motion, then the sensor:
//   illumination: I' = I * gain * tint[c]            (per channel, saturating)
//   motion_blur:  I' = I (*) k, k a normalised line of blur_px pixels at blur_angle_deg
//                 (image x right, angle counter-clockwise as seen on screen), cv::filter2D
//   sensor_noise: I' = I + N(0, noise_sigma^2) per pixel and channel (cv::RNG seeded from the
//                 run's generator, so runs repeat)
// Events of one kind that overlap compose (gains multiply, blurs apply in turn, noises add).
#include <opencv2/core.hpp>
#include <vector>

#include "scenario/scenario.h"
#include "sim/pipeline/random.h"

namespace skytrack::sim {

// True when any illumination/blur/noise event covers `frame`.
bool HasImageEffects(const std::vector<scenario::EventSpec>& events, int frame);

// Applies the events covering `frame` to `rgb` (CV_8UC3, RGB order). Draws one seed from `rng`
// per noise event applied.
void ApplyImageEffects(const std::vector<scenario::EventSpec>& events, int frame, cv::Mat* rgb,
                       Rng& rng);

// The normalised line kernel of a motion blur (CV_32F, odd square size >= 1).
cv::Mat MotionBlurKernel(double blur_px, double angle_deg);

}  // namespace skytrack::sim
