#include "sim/flight/gimbal.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skytrack::sim::flight {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Rad2Deg(double r) { return r * 180.0 / kPi; }

bool PanIsContinuous(const scenario::GimbalSpec& s) { return s.pan_max_deg - s.pan_min_deg >= 360.0; }

// The representative of `pan` (mod 360) inside [min, max], or the nearer limit.
double ClampPan(const scenario::GimbalSpec& s, double pan_deg) {
  if (PanIsContinuous(s)) return geometry::Wrap180(pan_deg);
  double best = std::clamp(pan_deg, s.pan_min_deg, s.pan_max_deg);
  double best_err = std::abs(geometry::Wrap180(best - pan_deg));
  for (double k : {-360.0, 0.0, 360.0}) {
    const double cand = pan_deg + k;
    if (cand >= s.pan_min_deg && cand <= s.pan_max_deg) return cand;
    const double c = std::clamp(cand, s.pan_min_deg, s.pan_max_deg);
    const double err = std::abs(geometry::Wrap180(c - pan_deg));
    if (err < best_err) best = c, best_err = err;
  }
  return best;
}

double Toward(double from, double to, double max_step) {
  return from + std::clamp(to - from, -max_step, max_step);
}

}  // namespace

GimbalModel GimbalModel::FromSpec(const scenario::GimbalSpec& spec,
                                  const GroundHeightFn& ground_height_m) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("gimbal: " + what); };
  if (!(spec.pan_min_deg < spec.pan_max_deg)) fail("pan_min_deg must be < pan_max_deg");
  if (!(spec.tilt_min_deg < spec.tilt_max_deg)) fail("tilt_min_deg must be < tilt_max_deg");
  if (!(spec.slew_rate_dps > 0)) fail("slew_rate_dps must be > 0");
  if (!(spec.follow_lag_s >= 0)) fail("follow_lag_s must be >= 0");
  if (!(spec.jitter_deg >= 0)) fail("jitter_deg must be >= 0");
  if (spec.mode == scenario::GimbalMode::kScripted && spec.script.empty())
    fail("scripted mode needs at least one script keyframe");
  for (size_t i = 1; i < spec.script.size(); ++i)
    if (!(spec.script[i].t_s > spec.script[i - 1].t_s))
      fail("script keyframe times must increase");
  GimbalModel m;
  m.spec = spec;
  for (const scenario::GimbalKeyframe& f : spec.script) {
    if (!f.aim_m) {
      m.aim_W.emplace_back();
      continue;
    }
    const std::vector<double>& p = *f.aim_m;
    if (p.size() != 2 && p.size() != 3) fail("script aim_m must have 2 or 3 values");
    if (f.pan_deg || f.tilt_deg) fail("a script keyframe gives either pan/tilt or aim_m");
    const double up_m = p.size() == 3 ? p[2] : ground_height_m ? ground_height_m(p[0], p[1]) : 0.0;
    const Eigen::Vector3d aim(p[0], p[1], up_m);
    if (!aim.allFinite()) fail("script aim_m must be finite");
    m.aim_W.emplace_back(aim);
  }
  return m;
}

geometry::GimbalAngles LineOfSightAngles(const GimbalInputs& in, const Eigen::Vector3d& aim_W) {
  // Line of sight in the body frame (x nose, y right, z down).
  const Eigen::Vector3d d_B = in.R_WB.transpose() * (aim_W - in.p_WC);
  geometry::GimbalAngles g;
  g.azimuth_deg = Rad2Deg(std::atan2(d_B.y(), d_B.x()));
  g.elevation_deg = Rad2Deg(std::atan2(-d_B.z(), std::hypot(d_B.x(), d_B.y())));
  g.roll_deg = 0;
  return g;
}

geometry::GimbalAngles ScriptedAngles(const GimbalModel& m, const GimbalInputs& in) {
  const auto& k = m.spec.script;
  const double t_s = in.t_s;
  // Keyframe i's body angles at this pose.
  auto angles = [&](size_t i) {
    const scenario::GimbalKeyframe& f = k[i];
    if (i < m.aim_W.size() && m.aim_W[i]) {
      geometry::GimbalAngles g = LineOfSightAngles(in, *m.aim_W[i]);
      g.roll_deg = f.roll_deg;
      return g;
    }
    return geometry::GimbalAngles{f.pan_deg.value_or(scenario::kKeyframePanDeg),
                                  f.tilt_deg.value_or(scenario::kKeyframeTiltDeg), f.roll_deg};
  };
  if (t_s <= k.front().t_s) return angles(0);
  if (t_s >= k.back().t_s) return angles(k.size() - 1);
  const auto hi_it = std::upper_bound(k.begin(), k.end(), t_s,
                                      [](double t, const scenario::GimbalKeyframe& f) { return t < f.t_s; });
  const size_t hi = static_cast<size_t>(hi_it - k.begin()), lo = hi - 1;
  const double a = (t_s - k[lo].t_s) / (k[hi].t_s - k[lo].t_s);
  const double roll_deg = k[lo].roll_deg + a * (k[hi].roll_deg - k[lo].roll_deg);
  const bool aim_lo = lo < m.aim_W.size() && m.aim_W[lo].has_value();
  const bool aim_hi = hi < m.aim_W.size() && m.aim_W[hi].has_value();
  if (aim_lo && aim_hi) {
    // The aim point moves along the ground from one point to the other.
    geometry::GimbalAngles g = LineOfSightAngles(in, *m.aim_W[lo] + a * (*m.aim_W[hi] - *m.aim_W[lo]));
    g.roll_deg = roll_deg;
    return g;
  }
  const geometry::GimbalAngles g0 = angles(lo), g1 = angles(hi);
  if (aim_lo || aim_hi)  // mixed: pan the short way (line-of-sight pan is in (-180, 180])
    return {geometry::Wrap180(g0.azimuth_deg + a * geometry::Wrap180(g1.azimuth_deg - g0.azimuth_deg)),
            g0.elevation_deg + a * (g1.elevation_deg - g0.elevation_deg), roll_deg};
  return {g0.azimuth_deg + a * (g1.azimuth_deg - g0.azimuth_deg),
          g0.elevation_deg + a * (g1.elevation_deg - g0.elevation_deg), roll_deg};
}

geometry::GimbalAngles DesiredAngles(const GimbalModel& m, const GimbalInputs& in,
                                     const Eigen::Vector3d& aim_W) {
  geometry::GimbalAngles g = m.spec.mode == scenario::GimbalMode::kScripted
                                 ? ScriptedAngles(m, in)
                                 : LineOfSightAngles(in, aim_W);
  g.azimuth_deg = ClampPan(m.spec, g.azimuth_deg);
  g.elevation_deg = std::clamp(g.elevation_deg, m.spec.tilt_min_deg, m.spec.tilt_max_deg);
  g.roll_deg = geometry::Wrap180(g.roll_deg);
  return g;
}

GimbalState InitialGimbalState(const GimbalModel& m, const GimbalInputs& in) {
  GimbalState s;
  s.t_s = in.t_s;
  switch (m.spec.mode) {
    case scenario::GimbalMode::kStare:
    case scenario::GimbalMode::kTrack:  // track: staring until the first command
      s.aim_W = {m.spec.stare_point_m[0], m.spec.stare_point_m[1], m.spec.stare_point_m[2]};
      s.aim_valid = true;
      break;
    case scenario::GimbalMode::kFollow:
      if (in.follow_target_W) {
        s.aim_W = s.target_W = *in.follow_target_W;
        s.aim_valid = s.target_valid = true;
      }
      break;
    case scenario::GimbalMode::kScripted:
      break;
  }
  if (m.spec.mode == scenario::GimbalMode::kScripted || s.aim_valid) {
    s.angles = DesiredAngles(m, in, s.aim_W);
  } else {
    // Follow mode before the entity exists: straight down, within the limits.
    s.angles = {ClampPan(m.spec, 0.0), std::clamp(-90.0, m.spec.tilt_min_deg, m.spec.tilt_max_deg), 0};
  }
  return s;
}

void Step(const GimbalModel& m, const GimbalInputs& in, GimbalState* s, double dt_s) {
  if (!(dt_s >= 0)) throw std::invalid_argument("gimbal Step: dt_s must be >= 0");
  s->t_s = in.t_s;
  // 1. Aim point.
  if (m.spec.mode == scenario::GimbalMode::kStare) {
    s->aim_W = {m.spec.stare_point_m[0], m.spec.stare_point_m[1], m.spec.stare_point_m[2]};
    s->aim_valid = true;
  } else if ((m.spec.mode == scenario::GimbalMode::kFollow ||
              m.spec.mode == scenario::GimbalMode::kTrack) &&
             in.follow_target_W) {
    // Track mode: the commanded aim point goes through the same lag as a followed entity.
    const Eigen::Vector3d& x1 = *in.follow_target_W;
    if (!s->aim_valid || m.spec.follow_lag_s <= 0) {
      s->aim_W = x1;
    } else if (dt_s > 0) {
      // Exact step of T a' = x - a for x moving linearly from the last target to x1
      // (first-order hold): a1 = x1 - vT + e^(-dt/T) (a0 - x0 + vT), v = (x1 - x0) / dt.
      const double T = m.spec.follow_lag_s;
      const Eigen::Vector3d x0 = s->target_valid ? s->target_W : x1;
      const Eigen::Vector3d vT = (x1 - x0) * (T / dt_s);
      s->aim_W = x1 - vT + std::exp(-dt_s / T) * (s->aim_W - x0 + vT);
    }
    s->aim_valid = true;
    s->target_W = x1;
    s->target_valid = true;
  } else if (m.spec.mode == scenario::GimbalMode::kFollow) {
    s->target_valid = false;  // the entity is absent: a later return starts a fresh ramp
  }
  // Track mode without a command: the aim point is held (ground-stabilised), the lag's ramp too.
  // Follow mode without a target yet (or any more): hold the current angles.
  if (m.spec.mode == scenario::GimbalMode::kFollow && !s->aim_valid) return;
  // 2-3. Desired angles, clamped, approached at the slew rate.
  const geometry::GimbalAngles want = DesiredAngles(m, in, s->aim_W);
  const double max_step = m.spec.slew_rate_dps * dt_s;
  geometry::GimbalAngles& g = s->angles;
  if (PanIsContinuous(m.spec)) {
    g.azimuth_deg = geometry::Wrap180(
        g.azimuth_deg + std::clamp(geometry::Wrap180(want.azimuth_deg - g.azimuth_deg), -max_step, max_step));
  } else {
    g.azimuth_deg = Toward(g.azimuth_deg, want.azimuth_deg, max_step);
  }
  g.elevation_deg = Toward(g.elevation_deg, want.elevation_deg, max_step);
  g.roll_deg = geometry::Wrap180(
      g.roll_deg + std::clamp(geometry::Wrap180(want.roll_deg - g.roll_deg), -max_step, max_step));
}

geometry::GimbalAngles PointingWithJitter(const GimbalModel& m, const GimbalState& s,
                                          std::mt19937_64* rng) {
  geometry::GimbalAngles g = s.angles;
  if (m.spec.jitter_deg > 0) {
    if (!rng) throw std::invalid_argument("gimbal: jitter_deg > 0 needs a random generator");
    std::normal_distribution<double> n(0.0, m.spec.jitter_deg);
    g.azimuth_deg += n(*rng);
    g.elevation_deg += n(*rng);
    g.roll_deg += n(*rng);
    g.elevation_deg = std::clamp(g.elevation_deg, -90.0, 90.0);
  }
  return g;
}

}  // namespace skytrack::sim::flight
