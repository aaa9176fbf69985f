#include "tracker/reacquire_stage.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "geometry/metadata.h"
#include "geometry/ray.h"
#include "tracker/counters.h"

namespace skytrack::tracker {
namespace {

int MajorityClass(const std::vector<ReacquireSample>& samples, size_t begin, size_t end) {
  std::map<int, int> votes;
  for (size_t i = begin; i < end; ++i)
    if (samples[i].class_id >= 0) ++votes[samples[i].class_id];
  int best = -1, best_votes = 0;
  for (const auto& [c, n] : votes)  // ascending class: a tie keeps the smaller
    if (n > best_votes) best = c, best_votes = n;
  return best;
}

double Number(const nlohmann::json& j, const std::string& key, const std::string& path,
              const std::string& field) {
  if (!j.contains(key) || !j.at(key).is_number() || !std::isfinite(j.at(key).get<double>()))
    throw InputError({path, 0, 0}, field + "." + key, j.contains(key) ? j.at(key).dump() : "",
                     "must be a finite number");
  return j.at(key).get<double>();
}

}  // namespace

ReacquireCalibration ReadReacquireCalibration(const std::string& path) {
  CheckReadableFile(path);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("not JSON: ") + e.what() +
                               " (written by skytrack calibrate-reacquire)");
  }
  if (!j.is_object() || !j.contains("maps") || !j.at("maps").is_object())
    throw InputError({path, 0, 0}, "maps", "", "must be an object of calibration maps by appearance "
                                               "(written by skytrack calibrate-reacquire)");
  ReacquireCalibration c;
  c.path = path;
  for (const auto& [name, m] : j.at("maps").items()) {
    const std::string field = "maps." + name;
    if (!m.is_object()) throw InputError({path, 0, 0}, field, m.dump(), "must be an object");
    ReacquireCalibrationMap map;
    map.a = Number(m, "a", path, field);
    map.b = Number(m, "b", path, field);
    map.max_abs_llr = Number(m, "max_abs_llr", path, field);
    map.threshold_llr = Number(m, "threshold_llr", path, field);
    map.margin_llr = Number(m, "margin_llr", path, field);
    if (map.margin_llr < 0)
      throw InputError({path, 0, 0}, field + ".margin_llr", m.at("margin_llr").dump(), "must be >= 0");
    if (map.b > 0)
      throw InputError({path, 0, 0}, field + ".b", m.at("b").dump(),
                       "must be <= 0 (a larger distance is less alike)");
    if (!(map.max_abs_llr > 0))
      throw InputError({path, 0, 0}, field + ".max_abs_llr", m.at("max_abs_llr").dump(), "must be > 0");
    c.maps[name] = map;
  }
  if (!c.maps.count("none"))
    throw InputError({path, 0, 0}, "maps.none", "", "required: the kinematics-only threshold");
  return c;
}

const ReacquireCalibrationMap& CalibrationMapFor(const ReacquireCalibration& calibration,
                                                 const std::string& name) {
  const auto it = calibration.maps.find(name);
  if (it == calibration.maps.end()) {
    std::string have;
    for (const auto& [n, m] : calibration.maps) have += (have.empty() ? "" : ", ") + n;
    throw InputError({calibration.path, 0, 0}, "maps." + name, "",
                     "no calibration for this appearance (it has: " + have +
                         "); run skytrack calibrate-reacquire with it");
  }
  return it->second;
}

FootProjector::FootProjector(std::optional<geometry::Geodetic> anchor) {
  if (anchor) local_.emplace(*anchor);
}

bool FootProjector::Project(const BoundingBox& box, const FrameMetadata& md, int width_px,
                            int height_px, Eigen::Vector2d* en, double* std_m) {
  if (!(std::isfinite(md.frame_center_latitude_deg) && std::isfinite(md.frame_center_longitude_deg) &&
        std::isfinite(md.frame_center_elevation_m)) ||
      width_px <= 0 || height_px <= 0)
    return false;
  if (!local_)
    local_.emplace(md.frame_center_latitude_deg, md.frame_center_longitude_deg, md.frame_center_elevation_m);
  const double ground_z =
      local_->ToEnu(md.frame_center_latitude_deg, md.frame_center_longitude_deg, md.frame_center_elevation_m).z();
  const geometry::PinholeCamera cam = geometry::CameraFromMetadata(md, *local_, width_px, height_px);
  const Eigen::Vector2d foot(box.x_px + 0.5 * box.w_px, box.y_px + box.h_px);
  if (!foot.allFinite()) return false;
  auto ground = [&](const Eigen::Vector2d& uv) {
    return geometry::IntersectHorizontalPlane(cam.pose().p_WC, cam.RayDirection_W(uv), ground_z);
  };
  const auto hit = ground(foot);
  if (!hit || !hit->allFinite()) return false;
  *en = hit->head<2>();
  if (std_m) {
    const double e_px = 1.0 + 0.05 * std::fabs(box.h_px);
    double spread = 0;
    for (const Eigen::Vector2d& step : {Eigen::Vector2d(e_px, 0), Eigen::Vector2d(0, e_px)}) {
      const auto moved = ground(foot + step);
      // A pixel whose ray misses the ground: the point is as uncertain as the whole view.
      spread = std::max(spread, moved && moved->allFinite() ? (moved->head<2>() - *en).norm()
                                                            : std::numeric_limits<double>::infinity());
    }
    *std_m = spread;
  }
  return true;
}

ReacquireSample SampleOf(const Detection& detection, const FrameContext& frame,
                         FootProjector* projector) {
  ReacquireSample s;
  s.frame = frame.frame;
  s.t_s = frame.t_s;
  s.class_id = detection.class_id;
  s.box = detection.box;
  Eigen::Vector2d en;
  if (frame.metadata &&
      projector->Project(detection.box, *frame.metadata, frame.image_width_px, frame.image_height_px,
                         &en, &s.ground_std_m)) {
    s.on_ground = true;
    s.east_m = en.x();
    s.north_m = en.y();
  }
  return s;
}

LostIdentity LostIdentityOf(int id, const std::vector<ReacquireSample>& samples,
                            const ReacquireOptions& o) {
  if (samples.empty()) throw std::invalid_argument("LostIdentityOf: no samples");
  LostIdentity l;
  l.id = id;
  l.class_id = MajorityClass(samples, 0, samples.size());
  const ReacquireSample& last = samples.back();
  l.last_seen_s = last.t_s;
  l.last_seen_frame = last.frame;
  l.last_row_frame = last.frame;
  const bool ground = last.on_ground;
  l.state.frame = ground ? ReacquireFrame::kGround : ReacquireFrame::kPixel;
  // The samples of the window, of the last sample's kind.
  std::vector<std::pair<double, Eigen::Vector2d>> pts;
  for (const ReacquireSample& s : samples) {
    if (last.t_s - s.t_s > o.fit_window_s) continue;
    if (ground && !s.on_ground) continue;
    pts.push_back({s.t_s - last.t_s, ground ? Eigen::Vector2d(s.east_m, s.north_m)
                                            : Eigen::Vector2d(s.box.cx_px(), s.box.cy_px())});
  }
  Eigen::Vector2d p = pts.back().second, v = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  const size_t n = pts.size();
  double mean_t = 0;
  for (const auto& [t, x] : pts) mean_t += t / double(n);
  double stt = 0;
  for (const auto& [t, x] : pts) stt += (t - mean_t) * (t - mean_t);
  if (n >= 3 && stt > 1e-9) {
    Eigen::Vector2d mean_x = Eigen::Vector2d::Zero();
    for (const auto& [t, x] : pts) mean_x += x / double(n);
    Eigen::Vector2d stx = Eigen::Vector2d::Zero();
    for (const auto& [t, x] : pts) stx += (t - mean_t) * (x - mean_x);
    v = stx / stt;
    p = mean_x + v * (0.0 - mean_t);  // the line at the last sample's time
    for (const auto& [t, x] : pts) {
      const Eigen::Vector2d r = x - (mean_x + v * (t - mean_t));
      cov += r * r.transpose() / double(n - 2);
    }
    // Symmetric positive semi-definite exactly (rounding of nearly collinear residuals).
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(0.5 * (cov + cov.transpose()));
    const Eigen::Vector2d lambda = eig.eigenvalues().cwiseMax(0.0);
    cov = eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
    cov(0, 1) = cov(1, 0) = 0.5 * (cov(0, 1) + cov(1, 0));
    cov(0, 0) = std::max(cov(0, 0), 0.0);
    cov(1, 1) = std::max(cov(1, 1), 0.0);
    const double limit = std::sqrt(cov(0, 0) * cov(1, 1)) * (1 - 1e-12);
    cov(0, 1) = cov(1, 0) = std::clamp(cov(0, 1), -limit, limit);
  }
  l.state.x = p.x();
  l.state.y = p.y();
  l.state.vx = v.x();
  l.state.vy = v.y();
  l.state.cov_xx = cov(0, 0);
  l.state.cov_xy = cov(0, 1);
  l.state.cov_yy = cov(1, 1);
  const size_t keep = static_cast<size_t>(o.gallery_size);
  for (size_t i = samples.size() > keep ? samples.size() - keep : 0; i < samples.size(); ++i)
    if (samples[i].feature && !samples[i].feature->values.empty()) l.gallery.push_back(*samples[i].feature);
  return l;
}

NewTrack NewTrackOf(long key, const std::vector<ReacquireSample>& samples, const ReacquireOptions& o) {
  if (samples.empty()) throw std::invalid_argument("NewTrackOf: no samples");
  const size_t n = std::min(samples.size(), static_cast<size_t>(o.min_hits));
  NewTrack t;
  t.key = key;
  t.class_id = MajorityClass(samples, 0, n);
  const ReacquireSample& first = samples.front();
  t.first_seen_s = first.t_s;
  t.first_seen_frame = first.frame;
  t.hits = static_cast<int>(n);
  t.state.frame = first.on_ground ? ReacquireFrame::kGround : ReacquireFrame::kPixel;
  t.state.x = first.on_ground ? first.east_m : first.box.cx_px();
  t.state.y = first.on_ground ? first.north_m : first.box.cy_px();
  t.state.cov_xx = t.state.cov_yy = 0;  // the gate's floor
  t.state.cov_xy = 0;
  for (size_t i = 0; i < n; ++i)
    if (samples[i].feature && !samples[i].feature->values.empty()) t.features.push_back(*samples[i].feature);
  return t;
}

CalibratedAppearanceScorer::CalibratedAppearanceScorer(const ReacquireAppearance* appearance,
                                                       ReacquireCalibrationMap map,
                                                       double no_feature_llr)
    : appearance_(appearance), map_(map), no_feature_llr_(no_feature_llr) {}

double CalibratedAppearanceScorer::LlrOfDistance(double distance) const {
  const double v = map_.a + map_.b * distance;
  if (!std::isfinite(v)) return 0;
  return std::clamp(v, -map_.max_abs_llr, map_.max_abs_llr);
}

double CalibratedAppearanceScorer::Llr(const NewTrack& track, const LostIdentity& identity) const {
  if (!appearance_) return 0;
  double d = 0;
  if (!appearance_->Distance(identity.gallery, track.features, &d)) return no_feature_llr_;
  return LlrOfDistance(d);
}

namespace {

class ReacquiringAssociator final : public Associator {
 public:
  ReacquiringAssociator(std::unique_ptr<Associator> inner, ReacquireStageSetup setup)
      : inner_(std::move(inner)), setup_(std::move(setup)), projector_(setup_.anchor) {
    const std::string name = setup_.appearance ? setup_.appearance->appearance_name() : "none";
    map_ = CalibrationMapFor(setup_.calibration, name);
    const ReacquireCalibrationMap& none = CalibrationMapFor(setup_.calibration, "none");
    options_ = setup_.options;
    options_.threshold_llr = map_.threshold_llr + options_.threshold_shift;
    options_.margin_llr = map_.margin_llr;
    const double no_feature =
        options_.appearance_weight > 0 ? (map_.threshold_llr - none.threshold_llr) / options_.appearance_weight : 0;
    scorer_ = std::make_unique<CalibratedAppearanceScorer>(setup_.appearance, map_, no_feature);
    std::string error;
    if (!options_.IsValid(&error)) throw std::invalid_argument("reacquire: " + error);
  }

  std::string name() const override { return inner_->name(); }
  // Online, the inner associator's tracks as they are (re-acquisition relabels at Finish).
  std::vector<TrackBox> ConfirmedTracks() const override { return inner_->ConfirmedTracks(); }

  void ProcessFrame(const FrameInput& frame) override {
    inner_->ProcessFrame(frame);
    FrameRecord rec;
    rec.frame = frame.context.frame;
    rec.t_s = frame.context.t_s;
    std::vector<AppearanceFeature> features;
    if (setup_.appearance) setup_.appearance->Describe(frame, &features);
    features.resize(frame.observations.size());
    for (size_t i = 0; i < frame.observations.size(); ++i) {
      const Detection& d = frame.observations[i].detection;
      rec.dets.push_back({SampleOf(d, frame.context, &projector_), d.score, std::move(features[i])});
    }
    frame_index_[rec.frame] = frames_.size();
    frames_.push_back(std::move(rec));
  }

  std::vector<TrackBox> Finish() override {
    if (finished_) return rows_;
    finished_ = true;
    rows_ = inner_->Finish();
    Relabel();
    return rows_;
  }

  std::map<std::string, double> Stats() const override {
    auto s = inner_->Stats();
    MergeCounters(store_ ? store_->Stats() : IdentityStore(options_).Stats(), &s);
    MergeCounters({{"reacquire_threshold_llr", options_.threshold_llr},
                   {"reacquire_margin_llr", options_.margin_llr},
                   {"reacquire_tracks_relabelled", double(tracks_relabelled_)},
                   {"reacquire_rows_relabelled", double(rows_relabelled_)},
                   {"reacquire_rows_unmatched", double(rows_unmatched_)},
                   {"reacquire_invalid_states", double(invalid_states_)},
                   {"reacquire_tracks_split", double(tracks_split_)}},
                  &s);
    return s;
  }

 private:
  struct DetRecord {
    ReacquireSample sample;  // its feature pointer is set when a track takes it
    double score = 0;
    AppearanceFeature feature;
  };
  struct FrameRecord {
    int frame = 0;
    double t_s = 0;
    std::vector<DetRecord> dets;
  };
  struct Track {
    int id = 0;                 // the associator's
    int out_id = 0;             // after re-acquisition
    int first_frame = 0, last_row_frame = 0;
    std::vector<ReacquireSample> samples;
    std::vector<size_t> rows;
  };

  // The detection of `frame` a row was made from (same box and score); null for a predicted box.
  const DetRecord* DetectionOf(const TrackBox& row) const {
    const auto it = frame_index_.find(row.frame);
    if (it == frame_index_.end()) return nullptr;
    for (const DetRecord& d : frames_[it->second].dets) {
      const BoundingBox& b = d.sample.box;
      if (b.x_px == row.box.x_px && b.y_px == row.box.y_px && b.w_px == row.box.w_px &&
          b.h_px == row.box.h_px && d.score == row.confidence)
        return &d;
    }
    return nullptr;
  }

  void Relabel() {
    store_ = std::make_unique<IdentityStore>(options_);
    std::map<int, Track> tracks;  // by the associator's id
    for (size_t i = 0; i < rows_.size(); ++i) {
      const TrackBox& row = rows_[i];
      Track& t = tracks[row.id];
      if (t.rows.empty()) {
        t.id = t.out_id = row.id;
        t.first_frame = row.frame;
      }
      t.first_frame = std::min(t.first_frame, row.frame);
      t.last_row_frame = std::max(t.last_row_frame, row.frame);
      t.rows.push_back(i);
      const DetRecord* d = DetectionOf(row);
      if (!d) {
        ++rows_unmatched_;
        continue;
      }
      ReacquireSample s = d->sample;
      s.feature = &d->feature;
      t.samples.push_back(s);
    }
    for (auto& [id, t] : tracks)
      std::stable_sort(t.samples.begin(), t.samples.end(),
                       [](const ReacquireSample& a, const ReacquireSample& b) { return a.frame < b.frame; });
    if (options_.split_jumps) SplitJumps(&tracks);
    // Ends (by last row frame, then id) and confirmations (by frame), replayed frame by frame.
    std::vector<Track*> ends;
    std::map<int, std::vector<Track*>> confirms;
    // A track of fewer than min_hits detections neither claims nor leaves an identity.
    for (auto& [id, t] : tracks) {
      if (static_cast<int>(t.samples.size()) < options_.min_hits) continue;
      ends.push_back(&t);
      confirms[t.samples[size_t(options_.min_hits) - 1].frame].push_back(&t);
    }
    std::stable_sort(ends.begin(), ends.end(), [](const Track* a, const Track* b) {
      return a->last_row_frame != b->last_row_frame ? a->last_row_frame < b->last_row_frame : a->id < b->id;
    });
    size_t next_end = 0;
    for (const auto& [frame, candidates] : confirms) {
      const double now_s = frames_[frame_index_.at(frame)].t_s;
      while (next_end < ends.size() && ends[next_end]->last_row_frame < frame) {
        Track& t = *ends[next_end++];
        LostIdentity l = LostIdentityOf(t.out_id, t.samples, options_);
        l.last_row_frame = t.last_row_frame;
        try {
          store_->Add(std::move(l));
        } catch (const std::invalid_argument&) {
          ++invalid_states_;  // numerical trouble is counted, never fatal
        }
      }
      std::vector<NewTrack> news;
      std::map<long, Track*> by_key;
      for (Track* t : candidates) {
        news.push_back(NewTrackOf(t->id, t->samples, options_));
        by_key[t->id] = t;
      }
      for (const ReacquireMatch& m : store_->Match(news, now_s, *scorer_)) {
        Track& t = *by_key.at(m.track_key);
        t.out_id = m.id;
        ++tracks_relabelled_;
      }
    }
    for (const auto& [id, t] : tracks)
      for (size_t i : t.rows)
        if (rows_[i].id != t.out_id) {
          rows_[i].id = t.out_id;
          ++rows_relabelled_;
        }
    std::stable_sort(rows_.begin(), rows_.end(), [](const TrackBox& a, const TrackBox& b) {
      return a.frame != b.frame ? a.frame < b.frame : a.id < b.id;
    });
  }

  // Cuts each track where it jumps on the ground (header comment, split_jumps).
  void SplitJumps(std::map<int, Track>* tracks) {
    int next_id = 0;
    for (const auto& [id, t] : *tracks) next_id = std::max(next_id, id);
    std::map<int, Track> pieces;
    for (auto& [id, t] : *tracks) {
      const bool vehicle = ReacquireIsVehicleClass(MajorityClass(t.samples, 0, t.samples.size()));
      const double v = vehicle ? options_.max_speed_vehicle_m_s : options_.max_speed_person_m_s;
      std::vector<int> cuts;  // frames where a new piece begins
      for (size_t i = 1; i < t.samples.size(); ++i) {
        const ReacquireSample& a = t.samples[i - 1];
        const ReacquireSample& b = t.samples[i];
        if (!a.on_ground || !b.on_ground) continue;
        const double sa = std::max(a.ground_std_m, options_.min_std_m);
        const double sb = std::max(b.ground_std_m, options_.min_std_m);
        const double reach = v * (b.t_s - a.t_s) + 3.0 * std::sqrt(sa * sa + sb * sb);
        if (std::hypot(b.east_m - a.east_m, b.north_m - a.north_m) > reach) cuts.push_back(b.frame);
      }
      if (cuts.empty()) {
        pieces[id] = std::move(t);
        continue;
      }
      ++tracks_split_;
      // Piece k holds the rows and samples with cuts[k-1] <= frame < cuts[k].
      auto piece_of = [&cuts](int frame) {
        return static_cast<size_t>(std::upper_bound(cuts.begin(), cuts.end(), frame) - cuts.begin());
      };
      std::vector<Track> split(cuts.size() + 1);
      for (size_t k = 0; k < split.size(); ++k) split[k].id = split[k].out_id = k == 0 ? id : ++next_id;
      for (size_t r : t.rows) {
        Track& p = split[piece_of(rows_[r].frame)];
        if (p.rows.empty()) p.first_frame = p.last_row_frame = rows_[r].frame;
        p.first_frame = std::min(p.first_frame, rows_[r].frame);
        p.last_row_frame = std::max(p.last_row_frame, rows_[r].frame);
        p.rows.push_back(r);
      }
      for (const ReacquireSample& smp : t.samples) split[piece_of(smp.frame)].samples.push_back(smp);
      for (Track& p : split)
        if (!p.rows.empty()) pieces[p.id] = std::move(p);
    }
    *tracks = std::move(pieces);
  }

  std::unique_ptr<Associator> inner_;
  ReacquireStageSetup setup_;
  ReacquireOptions options_;
  ReacquireCalibrationMap map_;
  std::unique_ptr<CalibratedAppearanceScorer> scorer_;
  FootProjector projector_;
  std::vector<FrameRecord> frames_;
  std::map<int, size_t> frame_index_;
  std::unique_ptr<IdentityStore> store_;
  std::vector<TrackBox> rows_;
  bool finished_ = false;
  long tracks_relabelled_ = 0, rows_relabelled_ = 0, rows_unmatched_ = 0, invalid_states_ = 0;
  long tracks_split_ = 0;
};

}  // namespace

std::unique_ptr<Associator> MakeReacquiringAssociator(std::unique_ptr<Associator> inner,
                                                      ReacquireStageSetup setup) {
  if (!inner) throw std::invalid_argument("MakeReacquiringAssociator: no associator");
  return std::make_unique<ReacquiringAssociator>(std::move(inner), std::move(setup));
}

}  // namespace skytrack::tracker
