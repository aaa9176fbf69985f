#include "control/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "geometry/metadata.h"
#include "geometry/ray.h"

namespace skytrack::control {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr int kVehicleClass = 3;  // MOT17 numbering: 1 pedestrian, 3 car

bool InMiddleHalf(const BoundingBox& b, int width_px, int height_px) {
  return std::fabs(b.cx_px() - 0.5 * width_px) < 0.25 * width_px &&
         std::fabs(b.cy_px() - 0.5 * height_px) < 0.25 * height_px;
}

}  // namespace

const char* ToString(LoopState state) {
  switch (state) {
    case LoopState::kWaiting: return "waiting";
    case LoopState::kLocked: return "locked";
    case LoopState::kHolding: return "holding";
    case LoopState::kSearching: return "searching";
  }
  return "waiting";
}

TrackController::TrackController(ControllerSetup setup) : setup_(std::move(setup)) {}

void TrackController::Designate(const BoundingBox& box, int class_id) {
  pending_box_ = box;
  class_id_ = class_id;
}

double TrackController::AimHeight(int class_id) const {
  return class_id == kVehicleClass ? setup_.spec.aim_height_vehicle_m : setup_.spec.aim_height_person_m;
}

double TrackController::MaxSpeed(int class_id) const {
  return class_id == kVehicleClass ? setup_.spec.max_speed_vehicle_m_s : setup_.spec.max_speed_person_m_s;
}

std::optional<Eigen::Vector2d> TrackController::Foot(const BoundingBox& box, const FrameMetadata& md,
                                                     double* ground_up_m) const {
  if (setup_.width_px <= 0 || setup_.height_px <= 0) return std::nullopt;
  // The ground plane: at the frame centre's height, else the last one known.
  double up = ground_up_m_;
  if (std::isfinite(md.frame_center_latitude_deg) && std::isfinite(md.frame_center_longitude_deg) &&
      std::isfinite(md.frame_center_elevation_m)) {
    up = setup_.frame
             .ToEnu(md.frame_center_latitude_deg, md.frame_center_longitude_deg,
                    md.frame_center_elevation_m)
             .z();
  } else if (!ground_known_) {
    return std::nullopt;
  }
  const geometry::PinholeCamera cam =
      geometry::CameraFromMetadata(md, setup_.frame, setup_.width_px, setup_.height_px);
  const Eigen::Vector2d foot(box.x_px + 0.5 * box.w_px, box.y_px + box.h_px);
  if (!foot.allFinite()) return std::nullopt;
  const auto hit = geometry::IntersectHorizontalPlane(cam.pose().p_WC, cam.RayDirection_W(foot), up);
  if (!hit || !hit->allFinite()) return std::nullopt;
  if (ground_up_m) *ground_up_m = up;
  return Eigen::Vector2d(hit->x(), hit->y());
}

Eigen::Vector2d TrackController::Velocity() const {
  if (history_.size() < 2) return Eigen::Vector2d::Zero();
  double mt = 0;
  Eigen::Vector2d mp = Eigen::Vector2d::Zero();
  for (const GroundPoint& g : history_) {
    mt += g.t_s;
    mp += g.en;
  }
  mt /= double(history_.size());
  mp /= double(history_.size());
  double stt = 0;
  Eigen::Vector2d stp = Eigen::Vector2d::Zero();
  for (const GroundPoint& g : history_) {
    stt += (g.t_s - mt) * (g.t_s - mt);
    stp += (g.t_s - mt) * (g.en - mp);
  }
  if (!(stt > 1e-9)) return Eigen::Vector2d::Zero();
  return stp / stt;
}

// Lost: dead reckoning from the last ground point with the last velocity.
void TrackController::BeginLoss() {
  ++losses_;
  if (!history_.empty()) {
    loss_en_ = history_.back().en;
    loss_t_s_ = history_.back().t_s;
  }
  loss_v_ = Velocity();
  state_ = LoopState::kHolding;
}

Eigen::Vector2d TrackController::Predicted(double t_s) const {
  const double dt = std::clamp(t_s - loss_t_s_, 0.0, setup_.spec.search_max_s);
  return loss_en_ + loss_v_ * dt;
}

bool TrackController::TryRedesignate(double t_s, const FrameMetadata& md,
                                     const std::vector<TrackBox>& tracks) {
  if (track_id_ > 0 && track_id_ != ignored_id_)
    for (const TrackBox& t : tracks)
      if (t.id == track_id_) {
        history_.clear();
        last_hit_t_s_ = t_s;
        ++locks_;
        state_ = LoopState::kLocked;
        return true;
      }
  const Eigen::Vector2d p = Predicted(t_s);
  const double radius = std::min(setup_.spec.max_radius_m,
                                 setup_.spec.designate_radius_m +
                                     MaxSpeed(class_id_) * std::max(0.0, t_s - loss_t_s_));
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (const TrackBox& t : tracks) {
    if (class_id_ > 0 && t.class_id > 0 && t.class_id != class_id_) continue;
    if (t.id == ignored_id_ || t.confidence <= 0) continue;  // coasting tracks are not taken
    // A track the loop saw before the loss, while it followed the target, is another object
    // (after an operator's designation, with no lock yet, any track may be the target's).
    if (locks_ > 0) {
      const auto first = first_seen_s_.find(t.id);
      if (first != first_seen_s_.end() && first->second <= loss_t_s_) continue;
    }
    const auto foot = Foot(t.box, md, nullptr);
    if (!foot) continue;
    const double d = (*foot - p).norm();
    if (d <= radius && (d < best_d || (d == best_d && t.id < best))) {
      best = t.id;
      best_d = d;
    }
  }
  if (best == 0) return false;
  if (track_id_ > 0) ++redesignations_;
  track_id_ = best;
  ignored_id_ = 0;
  last_hit_t_s_ = t_s;
  history_.clear();
  ++locks_;
  state_ = LoopState::kLocked;
  return true;
}

sim::flight::CommandRow TrackController::Step(int frame, double t_s, const FrameMetadata* md,
                                              const std::vector<TrackBox>& confirmed) {
  sim::flight::CommandRow row;
  row.frame = frame;
  row.t_s = t_s;
  const auto finish = [&]() {
    row.state = ToString(state_);
    row.track_id = state_ == LoopState::kWaiting ? 0 : track_id_;
    return row;
  };
  if (!md) {
    ++no_ground_;
    return finish();
  }
  if (std::isfinite(md->sensor_hfov_deg)) hfov_deg_ = md->sensor_hfov_deg;
  for (const TrackBox& t : confirmed) first_seen_s_.emplace(t.id, t_s);
  const scenario::TrackControlSpec& c = setup_.spec;
  const double lead_s = setup_.servo_lag_s + setup_.command_latency_frames * setup_.frame_period_s + c.lead_s;

  // The operator's designation: a standing prediction at its foot point.
  if (pending_box_) {
    double up = 0;
    if (const auto foot = Foot(*pending_box_, *md, &up)) {
      ground_up_m_ = up;
      ground_known_ = true;
      loss_en_ = *foot;
      loss_v_ = Eigen::Vector2d::Zero();
      loss_t_s_ = t_s;
      track_id_ = 0;
      history_.clear();
      state_ = LoopState::kHolding;
      ++designations_;
    } else {
      ++no_ground_;
    }
    pending_box_.reset();
  }
  if (state_ == LoopState::kWaiting) return finish();

  const TrackBox* track = nullptr;
  if (state_ == LoopState::kLocked) {
    for (const TrackBox& t : confirmed)
      if (t.id == track_id_) track = &t;
    if (!track) BeginLoss();
  }
  if (state_ != LoopState::kLocked && TryRedesignate(t_s, *md, confirmed)) {
    for (const TrackBox& t : confirmed)
      if (t.id == track_id_) track = &t;
  }

  if (state_ == LoopState::kLocked && track) {
    double up = ground_up_m_;
    const auto foot = Foot(track->box, *md, &up);
    if (!foot) {
      ++no_ground_;
      return finish();  // no command: the gimbal holds
    }
    ground_up_m_ = up;
    ground_known_ = true;
    if (track->class_id > 0) class_id_ = track->class_id;
    // A detection the target cannot have reached from the last accepted point (its class's top
    // speed, plus 1 m for the foot point's spread) is taken as a wrong association: the track
    // counts as coasting on this frame, and the aim keeps the dead reckoning.
    const bool detected = track->confidence > 0;
    bool plausible = true;
    if (!history_.empty()) {
      const double dt = t_s - history_.back().t_s;
      plausible = (*foot - history_.back().en).norm() <= MaxSpeed(class_id_) * dt + 1.0;
    }
    if (detected && plausible) last_hit_t_s_ = t_s;
    if (!plausible || t_s - last_hit_t_s_ > c.hold_s) {
      if (t_s - last_hit_t_s_ > c.hold_s) {
        // Coasting longer than hold_s: the track is lost to the loop (what it holds now may be
        // clutter picked up by a widening gate).
        BeginLoss();
        ignored_id_ = track_id_;
        const Eigen::Vector2d p = Predicted(t_s + lead_s);
        row.command.aim_W = Eigen::Vector3d(p.x(), p.y(), ground_up_m_ + AimHeight(class_id_));
        return finish();
      }
      const Eigen::Vector2d v = Velocity();
      const Eigen::Vector2d p = history_.back().en + v * (t_s - history_.back().t_s + lead_s);
      row.command.aim_W = Eigen::Vector3d(p.x(), p.y(), up + AimHeight(class_id_));
      return finish();
    }
    history_.push_back({t_s, *foot});
    if (track->box.h_px > 0) {
      last_height_px_ = track->box.h_px;
      last_hfov_deg_ = hfov_deg_;
    }
    while (!history_.empty() && history_.front().t_s < t_s - c.velocity_window_s) history_.erase(history_.begin());
    const Eigen::Vector2d v = Velocity();
    const Eigen::Vector2d aim = *foot + v * lead_s;
    row.command.aim_W = Eigen::Vector3d(aim.x(), aim.y(), up + AimHeight(class_id_));
    // Zoom: bring the box height into the band (from a detection, not a coasted prediction).
    const double h = track->box.h_px;
    if (track->confidence > 0 && h > 0 && hfov_deg_ > 0) {
      const bool centred = InMiddleHalf(track->box, setup_.width_px, setup_.height_px);
      const bool too_small = h < c.height_min_px && centred;
      if (!centred && !(h < c.height_min_px)) {
        // Off centre (the aim is behind): widen by the servo's rate to keep it in the image.
        row.command.hfov_deg = std::min(c.hfov_max_deg, hfov_deg_ * c.zoom_rate_max_per_s);
      } else if (too_small || h > c.height_max_px) {
        const double mid = 0.5 * (c.height_min_px + c.height_max_px);
        const double want = 2.0 * std::atan(std::tan(0.5 * hfov_deg_ * kDegToRad) * h / mid) / kDegToRad;
        row.command.hfov_deg = std::clamp(want, c.hfov_min_deg, c.hfov_max_deg);
      }
    }
    return finish();
  }

  // Holding or searching: aim at the prediction; widen the view once the hold is over.
  const double lost_s = t_s - loss_t_s_;
  // After an operator's designation (no track yet) the loop holds until a track appears: the
  // target was there moments ago, and widening would shrink it below the detector's reach.
  state_ = lost_s < c.hold_s || track_id_ == 0 ? LoopState::kHolding : LoopState::kSearching;
  const Eigen::Vector2d p = Predicted(t_s + lead_s);
  row.command.aim_W = Eigen::Vector3d(p.x(), p.y(), ground_up_m_ + AimHeight(class_id_));
  if (state_ == LoopState::kSearching) {
    // Wider, but not so wide that the target shrinks below the detector's reach: its last box
    // height h at field of view f becomes h tan(f/2) / tan(f'/2).
    double widest = c.search_hfov_deg;
    if (last_height_px_ > 0 && c.search_min_height_px > 0 && last_hfov_deg_ > 0)
      widest = std::min(widest, 2.0 * std::atan(std::tan(0.5 * last_hfov_deg_ * kDegToRad) *
                                                last_height_px_ / c.search_min_height_px) /
                                    kDegToRad);
    widest = std::clamp(widest, c.hfov_min_deg, c.hfov_max_deg);
    if (hfov_deg_ < widest) row.command.hfov_deg = widest;
  }
  return finish();
}

std::map<std::string, double> TrackController::Counters() const {
  return {{"designations", double(designations_)},
          {"locks", double(locks_)},
          {"losses", double(losses_)},
          {"redesignations", double(redesignations_)},
          {"frames_without_ground", double(no_ground_)}};
}

}  // namespace skytrack::control
