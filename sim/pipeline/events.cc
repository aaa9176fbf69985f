#include "sim/pipeline/events.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "core/mot_io.h"
#include "geometry/attitude.h"

namespace skytrack::sim::pipeline {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

// Key kinds of the open runs (EventKind values) and the occlusion blocker codes.
enum Blocker : int { kByTerrain, kByOccluder, kByEntity, kByUnknown };

std::string Num(double v) { return FormatNumber(v); }
std::string Round4(double v) { return FormatNumber(std::round(v * 1e4) / 1e4 + 0.0); }

double Wrap180(double deg) {
  double d = std::fmod(deg + 180.0, 360.0);
  if (d < 0) d += 360.0;
  return d - 180.0;
}

// Frames a duration needs at dt (a run of n frames spans n dt of motion: each frame's speed is
// over the period before it).
int FramesFor(double duration_s, double dt_s) {
  return std::max(1, int(std::ceil(duration_s / dt_s - 1e-9)));
}

EventKind ScriptedKind(scenario::EventKind k) {
  switch (k) {
    case scenario::EventKind::kDetectionGap: return EventKind::kDetectionGap;
    case scenario::EventKind::kIllumination: return EventKind::kIllumination;
    case scenario::EventKind::kMotionBlur: return EventKind::kMotionBlur;
    case scenario::EventKind::kSensorNoise: return EventKind::kSensorNoise;
  }
  throw std::logic_error("unknown scenario event kind");
}

// ln of the image scale: fx is proportional to 1 / tan(hfov / 2).
double LogScale(double hfov_deg) { return -std::log(std::tan(0.5 * hfov_deg / kDegPerRad)); }

Eigen::Matrix3d GimbalRotation(const SensorState& s) {
  geometry::GimbalAngles g;
  g.azimuth_deg = s.gimbal_pan_deg;
  g.elevation_deg = s.gimbal_tilt_deg;
  g.roll_deg = s.gimbal_roll_deg;
  return geometry::GimbalRotation_BG(g);
}

}  // namespace

EventFinder::EventFinder(const scenario::Scenario& scenario, const EventThresholds& thresholds)
    : scenario_(scenario),
      thresholds_(thresholds),
      dt_s_(1.0 / scenario.frame_rate_hz),
      moving_(scenario.entities.size(), false) {}

EventFinder::Run& EventFinder::Touch(const Key& key, int frame, bool* fresh) {
  auto [it, inserted] = open_.try_emplace(key);
  if (inserted) it->second.first_frame = frame;
  it->second.last_frame = frame;
  if (fresh) *fresh = inserted;
  return it->second;
}

void EventFinder::Add(const SimFrame& f) {
  if (f.frame != next_frame_)
    throw std::logic_error("EventFinder::Add: frame " + std::to_string(f.frame) + ", expected " +
                           std::to_string(next_frame_));
  if (f.entities.size() != scenario_.entities.size())
    throw std::logic_error("EventFinder::Add: one EntityFrameState per scenario entity expected");
  const int k = f.frame;
  const EventThresholds& th = thresholds_;
  bool fresh = false;

  for (size_t i = 0; i < f.entities.size(); ++i) {
    const EntityFrameState& e = f.entities[i];
    if (!e.active) continue;
    // Out of view: no pixel of its silhouette in the image.
    if (e.silhouette_px == 0) {
      Touch({int(EventKind::kOutOfView), int(i), 0, 0}, k, nullptr);
      continue;
    }
    // Occluded: one run per blocker that stops enough of the blocked sight lines.
    if (e.visibility < th.occlusion_visibility_below) {
      std::vector<Key> keys;
      for (const OcclusionCause& c : e.occluded_by) {
        if (c.share < th.occluder_min_share) continue;
        const int by = c.by == OcclusionCause::By::kTerrain    ? kByTerrain
                       : c.by == OcclusionCause::By::kOccluder ? kByOccluder
                                                                : kByEntity;
        keys.push_back({int(EventKind::kOcclusion), int(i), by, c.index});
      }
      if (keys.empty()) keys.push_back({int(EventKind::kOcclusion), int(i), kByUnknown, -1});
      for (const Key& key : keys) {
        Run& r = Touch(key, k, &fresh);
        r.extreme = fresh ? e.visibility : std::min(r.extreme, e.visibility);
      }
    }
  }

  // Overlap: pairs of gt boxes (gt is in id order).
  for (size_t a = 0; a < f.gt.size(); ++a)
    for (size_t b = a + 1; b < f.gt.size(); ++b) {
      const double iou = IoU(f.gt[a].box, f.gt[b].box);
      if (!(iou > th.overlap_iou_above)) continue;
      Run& r = Touch({int(EventKind::kOverlap), f.gt[a].id - 1, f.gt[b].id - 1, 0}, k, &fresh);
      r.extreme = fresh ? iou : std::max(r.extreme, iou);
    }

  std::vector<bool> moving(f.entities.size(), false);
  if (k > 1) {
    // Stops: ground speed over the frame period, for entities active in both frames.
    for (size_t i = 0; i < f.entities.size(); ++i) {
      const EntityFrameState& e = f.entities[i];
      const EntityFrameState& p = previous_.entities[i];
      if (!e.active || !p.active) continue;
      const double speed = std::hypot(e.east_m - p.east_m, e.north_m - p.north_m) / dt_s_;
      moving[i] = !(speed < th.stop_speed_below_mps);
      if (moving[i]) continue;
      Run& r = Touch({int(EventKind::kStop), int(i), 0, 0}, k, &fresh);
      if (fresh) r.after_motion = moving_[i];
    }

    const SensorState& s = f.sensor;
    const SensorState& ps = previous_.sensor;
    // Zoom: the rate of the image scale.
    const double zoom_rate = std::fabs(LogScale(s.hfov_deg) - LogScale(ps.hfov_deg)) / dt_s_;
    if (zoom_rate > th.zoom_scale_rate_above_per_s) {
      Run& r = Touch({int(EventKind::kZoom), 0, 0, 0}, k, &fresh);
      if (fresh) r.from = {ps.hfov_deg, 0, 0};
      r.to = {s.hfov_deg, 0, 0};
      r.extreme = std::max(fresh ? 0.0 : r.extreme, zoom_rate);
    }
    // Gimbal slew: the angle of the servo rotation between the frames.
    const Eigen::AngleAxisd turn(GimbalRotation(ps).transpose() * GimbalRotation(s));
    const double slew_dps = std::fabs(turn.angle()) * kDegPerRad / dt_s_;
    if (slew_dps > th.gimbal_slew_rate_above_dps) {
      Run& r = Touch({int(EventKind::kGimbalSlew), 0, 0, 0}, k, &fresh);
      if (fresh) r.from = {ps.gimbal_pan_deg, ps.gimbal_tilt_deg, ps.gimbal_roll_deg};
      r.to = {s.gimbal_pan_deg, s.gimbal_tilt_deg, s.gimbal_roll_deg};
      r.extreme = std::max(fresh ? 0.0 : r.extreme, slew_dps);
    }
    // Platform turn: the heading rate, one run per sense (clockwise positive).
    const double dh = Wrap180(s.platform_heading_deg - ps.platform_heading_deg);
    if (std::fabs(dh) / dt_s_ > th.platform_turn_rate_above_dps) {
      Run& r = Touch({int(EventKind::kPlatformTurn), dh > 0 ? 1 : -1, 0, 0}, k, &fresh);
      r.sum += dh;
    }
  }

  // Close every run this frame did not extend.
  for (auto it = open_.begin(); it != open_.end();) {
    if (it->second.last_frame == k) {
      ++it;
      continue;
    }
    const Key& key = it->first;
    Close(key, it->second, key[0] == int(EventKind::kStop) && moving[size_t(key[1])]);
    it = open_.erase(it);
  }

  moving_ = moving;
  previous_.entities = f.entities;
  previous_.sensor = f.sensor;
  ++next_frame_;
}

void EventFinder::Close(const Key& key, const Run& run, bool moving_next) {
  EventRecord r;
  r.kind = EventKind(key[0]);
  r.first_frame = run.first_frame;
  r.last_frame = run.last_frame;
  const int frames = run.last_frame - run.first_frame + 1;
  switch (r.kind) {
    case EventKind::kOutOfView:
      r.entities = {key[1] + 1};
      break;
    case EventKind::kOcclusion:
      r.entities = {key[1] + 1};
      switch (key[2]) {
        case kByOccluder:
          r.params = {{"by", "occluder"}, {"occluder", scenario_.occluders[size_t(key[3])].id}};
          break;
        case kByEntity:
          r.params = {{"by", "entity"}, {"occluding_entity", std::to_string(key[3] + 1)}};
          break;
        case kByTerrain: r.params = {{"by", "terrain"}}; break;
        default: r.params = {{"by", "unknown"}}; break;
      }
      r.params.emplace_back("min_visibility", Round4(run.extreme));
      break;
    case EventKind::kOverlap:
      r.entities = {key[1] + 1, key[2] + 1};
      r.params = {{"max_iou", Round4(run.extreme)}};
      break;
    case EventKind::kStop:
      if (!run.after_motion || frames < FramesFor(thresholds_.stop_min_duration_s, dt_s_)) return;
      r.entities = {key[1] + 1};
      r.params = {{"resumes", moving_next ? "1" : "0"}};
      break;
    case EventKind::kZoom:
      r.params = {{"from_hfov_deg", Round4(run.from[0])},
                  {"to_hfov_deg", Round4(run.to[0])},
                  {"max_rate_per_s", Round4(run.extreme)}};
      break;
    case EventKind::kGimbalSlew:
      r.params = {{"from_pan_deg", Round4(run.from[0])}, {"from_tilt_deg", Round4(run.from[1])},
                  {"to_pan_deg", Round4(run.to[0])},     {"to_tilt_deg", Round4(run.to[1])},
                  {"max_rate_dps", Round4(run.extreme)}};
      break;
    case EventKind::kPlatformTurn:
      if (frames < FramesFor(thresholds_.platform_turn_min_duration_s, dt_s_)) return;
      r.params = {{"direction", key[1] > 0 ? "clockwise" : "counter_clockwise"},
                  {"heading_change_deg", Round4(std::fabs(run.sum))}};
      break;
    default:
      throw std::logic_error("EventFinder: a scripted kind in an open run");
  }
  rows_.push_back(std::move(r));
}

std::vector<EventRecord> EventFinder::Finish() {
  for (const auto& [key, run] : open_) Close(key, run, false);
  open_.clear();
  std::vector<EventRecord> rows = rows_;
  // Scripted events, as the (resolved) scenario says them.
  for (const scenario::EventSpec& ev : scenario_.events) {
    EventRecord r;
    r.kind = ScriptedKind(ev.kind);
    r.first_frame = ev.first_frame;
    r.last_frame = ev.last_frame;
    switch (ev.kind) {
      case scenario::EventKind::kDetectionGap:
        for (const std::string& id : ev.entities)
          for (size_t i = 0; i < scenario_.entities.size(); ++i)
            if (scenario_.entities[i].id == id) r.entities.push_back(int(i) + 1);
        std::sort(r.entities.begin(), r.entities.end());
        r.entities.erase(std::unique(r.entities.begin(), r.entities.end()), r.entities.end());
        break;
      case scenario::EventKind::kIllumination:
        r.params = {{"gain", Num(ev.gain)},
                    {"tint_r", Num(ev.tint[0])},
                    {"tint_g", Num(ev.tint[1])},
                    {"tint_b", Num(ev.tint[2])}};
        break;
      case scenario::EventKind::kMotionBlur:
        r.params = {{"blur_px", Num(ev.blur_px)}, {"blur_angle_deg", Num(ev.blur_angle_deg)}};
        break;
      case scenario::EventKind::kSensorNoise:
        r.params = {{"noise_sigma", Num(ev.noise_sigma)}};
        break;
    }
    rows.push_back(std::move(r));
  }
  std::sort(rows.begin(), rows.end(), EventRecordLess);
  return rows;
}

}  // namespace skytrack::sim::pipeline
