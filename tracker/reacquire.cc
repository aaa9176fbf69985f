#include "tracker/reacquire.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "core/assignment.h"

namespace skytrack::tracker {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool Finite(const ReacquireState& s) {
  return std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.cov_xx) &&
         std::isfinite(s.cov_xy) && std::isfinite(s.cov_yy) && std::isfinite(s.vx) &&
         std::isfinite(s.vy);
}

// Positive semi-definite 2x2 (a small negative rounding, relative to the diagonal, is tolerated).
bool Psd(const ReacquireState& s) {
  const double tol = 1e-9 * std::max(1.0, std::fabs(s.cov_xx) + std::fabs(s.cov_yy));
  return s.cov_xx >= -tol && s.cov_yy >= -tol &&
         s.cov_xx * s.cov_yy - s.cov_xy * s.cov_xy >= -1e-9 * (std::fabs(s.cov_xx * s.cov_yy) + tol * tol);
}

}  // namespace

const OptionTable<ReacquireOptions>& ReacquireOptionTable() {
  using O = ReacquireOptions;
  static const auto t = OptionTable<O>()
      .Bool("enabled", &O::enabled,
            "re-acquire lost identities (false: the associator's tracks as they are)")
      .File("calibration", &O::calibration,
            "calibration of the appearance llr, threshold and margin per visual part (skytrack "
            "calibrate-reacquire; unset: the shipped models/reacquire-calibration.json)")
      .Real("threshold_shift", &O::threshold_shift, OptionRange::Closed(-100, 100),
            "added to the calibrated threshold of the match score (llr)")
      .Bool("split_jumps", &O::split_jumps,
            "cut a track where consecutive detections lie farther apart on the ground than its "
            "class can move (a jump to another target or clutter); the pieces may re-acquire")
      .Real("fit_window_s", &O::fit_window_s, OptionRange{0, 3600, true, false},
            "a lost track's last seconds that give its last velocity (least squares)")
      .Real("max_absence_s", &O::max_absence_s, OptionRange{0, 86400, true, false},
            "an identity absent longer than this (seconds) is forgotten")
      .Int("capacity", &O::capacity, OptionRange::Closed(1, 1000000),
           "identities held at most; when full the one seen longest ago goes first")
      .Int("gallery_size", &O::gallery_size, OptionRange::Closed(1, 1000),
           "appearance features kept per identity (the most recent)")
      .Int("min_hits", &O::min_hits, OptionRange::Closed(1, 1000),
           "detections a new track needs before it may claim an identity")
      .Real("max_speed_person_m_s", &O::max_speed_person_m_s, OptionRange{0, 1000, true, false},
            "plausible top speed of a non-vehicle class (m/s): the reachability gate")
      .Real("max_speed_vehicle_m_s", &O::max_speed_vehicle_m_s, OptionRange{0, 1000, true, false},
            "plausible top speed of a vehicle class, MOT17 3-6 (m/s): the reachability gate")
      .Real("max_speed_px_s", &O::max_speed_px_s, OptionRange{0, 1e6, true, false},
            "apparent top speed without metadata (pixels/s): the reachability gate")
      .Real("spread_person_m_s", &O::spread_person_m_s, OptionRange{0, 1000, true, false},
            "velocity change over an absence, per axis, of a non-vehicle class (m/s): the "
            "prediction's spread grows by it per second")
      .Real("spread_vehicle_m_s", &O::spread_vehicle_m_s, OptionRange{0, 1000, true, false},
            "the same for a vehicle class (m/s)")
      .Real("spread_px_s", &O::spread_px_s, OptionRange{0, 1e6, true, false},
            "the same without metadata (pixels/s)")
      .Real("min_std_m", &O::min_std_m, OptionRange{0, 1000, true, false},
            "floor of the ground position spread per axis (m)")
      .Real("min_std_px", &O::min_std_px, OptionRange{0, 10000, true, false},
            "floor of the pixel position spread per axis (px)")
      .Real("kinematic_weight", &O::kinematic_weight, OptionRange::Closed(0, 100),
            "weight of the kinematic log-likelihood ratio in the score")
      .Real("appearance_weight", &O::appearance_weight, OptionRange::Closed(0, 100),
            "weight of the appearance log-likelihood ratio in the score");
  return t;
}

bool ReacquireOptions::IsValid(std::string* error) const {
  if (!ReacquireOptionTable().Check(*this, error)) return false;
  if (!std::isfinite(threshold_llr)) {
    if (error) *error = "threshold_llr: " + FormatOptionValue(threshold_llr) + ": must be a finite number";
    return false;
  }
  if (!(margin_llr >= 0) || !std::isfinite(margin_llr)) {
    if (error) *error = "margin_llr: " + FormatOptionValue(margin_llr) + ": must be a finite number >= 0";
    return false;
  }
  return true;
}

bool ReacquireIsVehicleClass(int class_id) { return class_id >= 3 && class_id <= 6; }

bool ReacquireKinematics(const ReacquireOptions& o, const LostIdentity& identity,
                         const NewTrack& track, double* llr) {
  const ReacquireState& a = identity.state;
  const ReacquireState& b = track.state;
  if (a.frame != b.frame) return false;
  const double dt = track.first_seen_s - identity.last_seen_s;
  if (!(dt > 0)) return false;  // seen at the same time (or before): another target
  if (identity.last_row_frame > 0 && track.first_seen_frame > 0 &&
      track.first_seen_frame <= identity.last_row_frame)
    return false;
  const bool ground = a.frame == ReacquireFrame::kGround;
  const double v = ground ? (ReacquireIsVehicleClass(identity.class_id) ? o.max_speed_vehicle_m_s
                                                                         : o.max_speed_person_m_s)
                          : o.max_speed_px_s;
  const double s0 = ground ? o.min_std_m : o.min_std_px;
  // P = P_I + P_N + s0^2 I.
  const double pxx = a.cov_xx + b.cov_xx + s0 * s0;
  const double pxy = a.cov_xy + b.cov_xy;
  const double pyy = a.cov_yy + b.cov_yy + s0 * s0;
  const double half_tr = 0.5 * (pxx + pyy);
  const double disc = std::sqrt(std::max(0.0, 0.25 * (pxx - pyy) * (pxx - pyy) + pxy * pxy));
  const double lambda_max = half_tr + disc;
  const double r = v * dt + 3.0 * std::sqrt(std::max(lambda_max, 0.0));
  const double ex = b.x - a.x, ey = b.y - a.y;
  if (!(ex * ex + ey * ey <= r * r)) return false;
  const double dx = ex - a.vx * dt, dy = ey - a.vy * dt;
  // S = P + (s dt)^2 I.
  const double spread = ground ? (ReacquireIsVehicleClass(identity.class_id) ? o.spread_vehicle_m_s
                                                                              : o.spread_person_m_s)
                               : o.spread_px_s;
  const double g = (spread * dt) * (spread * dt);
  const double sxx = pxx + g, sxy = pxy, syy = pyy + g;
  const double det = sxx * syy - sxy * sxy;
  if (!(det > 0)) return false;
  const double maha = (syy * dx * dx - 2.0 * sxy * dx * dy + sxx * dy * dy) / det;
  if (llr)
    *llr = -std::log(2.0 * kPi) - 0.5 * std::log(det) - 0.5 * maha + std::log(kPi * r * r);
  return true;
}

IdentityStore::IdentityStore(const ReacquireOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("ReacquireOptions: " + error);
}

void IdentityStore::Add(LostIdentity identity) {
  if (!std::isfinite(identity.last_seen_s) || !Finite(identity.state) || !Psd(identity.state))
    throw std::invalid_argument("IdentityStore::Add: identity " + std::to_string(identity.id) +
                                ": non-finite time or state, or a covariance that is not positive "
                                "semi-definite");
  auto& g = identity.gallery;
  const size_t keep = static_cast<size_t>(options_.gallery_size);
  if (g.size() > keep) g.erase(g.begin(), g.end() - static_cast<std::ptrdiff_t>(keep));
  const int id = identity.id;
  identities_[id] = std::move(identity);
  ++stored_;
  while (identities_.size() > static_cast<size_t>(options_.capacity)) {
    // The one seen longest ago; the map is by id, so the first of equal times has the smaller id.
    auto oldest = identities_.begin();
    for (auto it = identities_.begin(); it != identities_.end(); ++it)
      if (it->second.last_seen_s < oldest->second.last_seen_s) oldest = it;
    identities_.erase(oldest);
    ++forgotten_by_capacity_;
  }
}

void IdentityStore::Forget(double now_s) {
  for (auto it = identities_.begin(); it != identities_.end();) {
    if (now_s - it->second.last_seen_s > options_.max_absence_s) {
      it = identities_.erase(it);
      ++forgotten_by_age_;
    } else {
      ++it;
    }
  }
}

std::vector<ReacquireMatch> IdentityStore::Match(const std::vector<NewTrack>& tracks,
                                                 double now_s, const AppearanceScorer& scorer) {
  Forget(now_s);
  // Candidates by key.
  std::vector<const NewTrack*> rows;
  rows.reserve(tracks.size());
  for (const NewTrack& t : tracks) {
    if (t.hits < options_.min_hits) {
      ++too_young_;
      continue;
    }
    rows.push_back(&t);
  }
  std::sort(rows.begin(), rows.end(),
            [](const NewTrack* a, const NewTrack* b) { return a->key < b->key; });
  for (size_t i = 1; i < rows.size(); ++i)
    if (rows[i]->key == rows[i - 1]->key)
      throw std::invalid_argument("IdentityStore::Match: two candidates with key " +
                                  std::to_string(rows[i]->key));
  if (rows.empty() || identities_.empty()) return {};

  // Pairs in the gate (row, identity), identities in id order; admissible: score > threshold.
  struct Pair {
    int row;
    const LostIdentity* identity;
    double score, kinematic, appearance;
  };
  std::vector<Pair> gated, pairs;
  for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
    const NewTrack& t = *rows[r];
    for (const auto& [id, identity] : identities_) {
      if (identity.class_id != t.class_id) {
        ++refused_by_class_;
        continue;
      }
      double k = 0;
      if (!ReacquireKinematics(options_, identity, t, &k)) {
        ++refused_by_gate_;
        continue;
      }
      const double a = scorer.Llr(t, identity);
      const double score = options_.kinematic_weight * k + options_.appearance_weight * a;
      if (!std::isfinite(score)) {
        ++refused_by_threshold_;
        continue;
      }
      gated.push_back({r, &identity, score, k, a});
      if (!(score > options_.threshold_llr)) {
        ++refused_by_threshold_;
        continue;
      }
      pairs.push_back({r, &identity, score, k, a});
    }
  }
  if (pairs.empty()) return {};

  // Columns: the identities with at least one admissible pair, in id order.
  std::vector<const LostIdentity*> cols;
  for (const Pair& p : pairs) cols.push_back(p.identity);
  std::sort(cols.begin(), cols.end(),
            [](const LostIdentity* a, const LostIdentity* b) { return a->id < b->id; });
  cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
  auto col_of = [&cols](const LostIdentity* id) {
    return static_cast<int>(
        std::lower_bound(cols.begin(), cols.end(), id,
                         [](const LostIdentity* a, const LostIdentity* b) { return a->id < b->id; }) -
        cols.begin());
  };
  // Weight score - threshold (> 0) for an admissible pair, 0 otherwise: the maximum-weight
  // complete assignment then holds the best one-to-one set of admissible pairs.
  Matrix w(static_cast<int>(rows.size()), static_cast<int>(cols.size()), 0.0);
  std::vector<int> pair_of(static_cast<size_t>(w.rows) * w.cols, -1);
  for (int k = 0; k < static_cast<int>(pairs.size()); ++k) {
    const int c = col_of(pairs[k].identity);
    w(pairs[k].row, c) = pairs[k].score - options_.threshold_llr;
    pair_of[static_cast<size_t>(pairs[k].row) * w.cols + c] = k;
  }
  const Assignment assignment = SolveMaxWeight(w);
  std::vector<ReacquireMatch> out;
  for (int r = 0; r < w.rows; ++r) {
    const int c = assignment.col_of_row[r];
    if (c < 0) continue;
    const int k = pair_of[static_cast<size_t>(r) * w.cols + c];
    if (k < 0) continue;
    const Pair& p = pairs[k];
    // Ambiguity: the best other explanation of the candidate (another identity in the gate) or
    // of the identity (another candidate in the gate) must score margin_llr below the match.
    double other = -std::numeric_limits<double>::infinity();
    for (const Pair& g : gated)
      if ((g.row == r) != (g.identity == p.identity)) other = std::max(other, g.score);
    if (options_.margin_llr > 0 && !(p.score - other >= options_.margin_llr)) {  // 0: off
      ++refused_by_ambiguity_;
      continue;
    }
    out.push_back({rows[r]->key, p.identity->id, p.score, p.kinematic, p.appearance});
  }
  for (const ReacquireMatch& m : out) identities_.erase(m.id);
  matched_ += static_cast<long>(out.size());
  return out;  // rows are in key order
}

std::map<std::string, double> IdentityStore::Stats() const {
  return {
      {"reacquire_stored", static_cast<double>(stored_)},
      {"reacquire_stored_now", static_cast<double>(identities_.size())},
      {"reacquire_matched", static_cast<double>(matched_)},
      {"reacquire_forgotten_by_age", static_cast<double>(forgotten_by_age_)},
      {"reacquire_forgotten_by_capacity", static_cast<double>(forgotten_by_capacity_)},
      {"reacquire_candidates_too_young", static_cast<double>(too_young_)},
      {"reacquire_refused_by_class", static_cast<double>(refused_by_class_)},
      {"reacquire_refused_by_gate", static_cast<double>(refused_by_gate_)},
      {"reacquire_refused_by_threshold", static_cast<double>(refused_by_threshold_)},
      {"reacquire_refused_by_ambiguity", static_cast<double>(refused_by_ambiguity_)},
  };
}

}  // namespace skytrack::tracker
