#include "sim/pipeline/effects.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace skytrack::sim::pipeline {
namespace {

bool CoversFrame(const scenario::EventSpec& ev, int frame) {
  return frame >= ev.first_frame && frame <= ev.last_frame;
}

bool IsImageEffect(scenario::EventKind k) {
  return k == scenario::EventKind::kIllumination || k == scenario::EventKind::kMotionBlur ||
         k == scenario::EventKind::kSensorNoise;
}

}  // namespace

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

double NormalQuantile(double p) {
  // Acklam (2003): rational approximations on the central region and the two tails.
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double lo = 0.02425, hi = 1 - lo;
  if (p < lo) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > hi) {
    const double q = std::sqrt(-2 * std::log(1 - p));
    return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

namespace {

// xoshiro256** (Blackman & Vigna, 2018), seeded through splitmix64.
struct Xoshiro256 {
  uint64_t s[4];
  explicit Xoshiro256(uint64_t seed) {
    for (auto& v : s) {
      seed += 0x9e3779b97f4a7c15ull;
      uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
      v = z ^ (z >> 31);
    }
  }
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t operator()() {
    const uint64_t r = Rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = Rotl(s[3], 45);
    return r;
  }
};

}  // namespace

ImageEffects::ImageEffects(const std::vector<scenario::EventSpec>& events) {
  for (const auto& ev : events) {
    if (!IsImageEffect(ev.kind)) continue;
    events_.push_back(ev);
    if (ev.kind == scenario::EventKind::kSensorNoise && ev.noise_sigma > 0) {
      Noise n{ev.first_frame, ev.last_frame, std::vector<int16_t>(65536)};
      for (int u = 0; u < 65536; ++u)
        n.table[size_t(u)] = int16_t(std::lround(ev.noise_sigma * NormalQuantile((u + 0.5) / 65536.0)));
      noise_.push_back(std::move(n));
    }
  }
}

bool ImageEffects::Covers(int frame) const {
  for (const auto& ev : events_)
    if (CoversFrame(ev, frame)) return true;
  return false;
}

void ImageEffects::Apply(int frame, cv::Mat* rgb, Rng& rng) const {
  // Illumination first (the light on the scene).
  for (const auto& ev : events_) {
    if (ev.kind != scenario::EventKind::kIllumination || !CoversFrame(ev, frame)) continue;
    const cv::Scalar m(ev.gain * ev.tint[0], ev.gain * ev.tint[1], ev.gain * ev.tint[2]);
    cv::multiply(*rgb, m, *rgb);
  }
  // Motion blur (the optics while the view moves).
  for (const auto& ev : events_) {
    if (ev.kind != scenario::EventKind::kMotionBlur || !CoversFrame(ev, frame) || ev.blur_px < 1.0)
      continue;
    cv::filter2D(*rgb, *rgb, -1, MotionBlurKernel(ev.blur_px, ev.blur_angle_deg), cv::Point(-1, -1),
                 0, cv::BORDER_REFLECT);
  }
  // Sensor noise last.
  for (const auto& n : noise_) {
    if (frame < n.first_frame || frame > n.last_frame) continue;
    Xoshiro256 gen(rng());
    const int16_t* table = n.table.data();
    for (int y = 0; y < rgb->rows; ++y) {
      uint8_t* row = rgb->ptr<uint8_t>(y);
      const int count = rgb->cols * rgb->channels();
      int i = 0;
      for (; i + 4 <= count; i += 4) {
        const uint64_t r = gen();
        for (int k = 0; k < 4; ++k) {
          const int v = row[i + k] + table[(r >> (16 * k)) & 0xffff];
          row[i + k] = uint8_t(v < 0 ? 0 : v > 255 ? 255 : v);
        }
      }
      const uint64_t r = gen();
      for (int k = 0; i < count; ++i, ++k) {
        const int v = row[i] + table[(r >> (16 * k)) & 0xffff];
        row[i] = uint8_t(v < 0 ? 0 : v > 255 ? 255 : v);
      }
    }
  }
}

}  // namespace skytrack::sim::pipeline
