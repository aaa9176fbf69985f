#include "sim/pipeline/effects.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace skytrack::sim {
namespace {

bool Covers(const scenario::EventSpec& ev, int frame) {
  return frame >= ev.first_frame && frame <= ev.last_frame;
}

bool IsImageEffect(scenario::EventKind k) {
  return k == scenario::EventKind::kIllumination || k == scenario::EventKind::kMotionBlur ||
         k == scenario::EventKind::kSensorNoise;
}

}  // namespace

bool HasImageEffects(const std::vector<scenario::EventSpec>& events, int frame) {
  for (const auto& ev : events)
    if (IsImageEffect(ev.kind) && Covers(ev, frame)) return true;
  return false;
}

cv::Mat MotionBlurKernel(double blur_px, double angle_deg) {
  const int half = int(std::ceil(0.5 * std::max(0.0, blur_px)));
  const int size = 2 * half + 1;
  cv::Mat k = cv::Mat::zeros(size, size, CV_32F);
  if (blur_px < 1.0) {
    k.at<float>(half, half) = 1.f;
    return k;
  }
  // Sample the segment densely and splat bilinearly, so fractional lengths and any angle work.
  const double a = angle_deg * M_PI / 180.0;
  const double dx = std::cos(a), dy = -std::sin(a);  // screen y points down
  const int samples = 8 * size;
  for (int s = 0; s <= samples; ++s) {
    const double t = (double(s) / samples - 0.5) * blur_px;
    const double x = half + t * dx, y = half + t * dy;
    const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    const double fx = x - x0, fy = y - y0;
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        const int xi = x0 + i, yj = y0 + j;
        if (xi < 0 || yj < 0 || xi >= size || yj >= size) continue;
        k.at<float>(yj, xi) += float((i ? fx : 1 - fx) * (j ? fy : 1 - fy));
      }
  }
  k /= cv::sum(k)[0];
  return k;
}

void ApplyImageEffects(const std::vector<scenario::EventSpec>& events, int frame, cv::Mat* rgb,
                       Rng& rng) {
  // Illumination first (the light on the scene).
  for (const auto& ev : events) {
    if (ev.kind != scenario::EventKind::kIllumination || !Covers(ev, frame)) continue;
    const cv::Scalar m(ev.gain * ev.tint[0], ev.gain * ev.tint[1], ev.gain * ev.tint[2]);
    cv::multiply(*rgb, m, *rgb);
  }
  // Motion blur (the optics while the view moves).
  for (const auto& ev : events) {
    if (ev.kind != scenario::EventKind::kMotionBlur || !Covers(ev, frame) || ev.blur_px < 1.0) continue;
    cv::filter2D(*rgb, *rgb, -1, MotionBlurKernel(ev.blur_px, ev.blur_angle_deg), cv::Point(-1, -1),
                 0, cv::BORDER_REFLECT);
  }
  // Sensor noise last.
  for (const auto& ev : events) {
    if (ev.kind != scenario::EventKind::kSensorNoise || !Covers(ev, frame) || ev.noise_sigma <= 0) continue;
    cv::RNG cvrng(rng());
    cv::Mat noise(rgb->size(), CV_16SC3);
    cvrng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(ev.noise_sigma));
    cv::Mat sum;
    cv::add(*rgb, noise, sum, cv::noArray(), CV_16SC3);
    sum.convertTo(*rgb, CV_8UC3);
  }
}

}  // namespace skytrack::sim
