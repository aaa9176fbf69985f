// The re-acquisition stage (tracker/reacquire_stage.h) around an associator: what a user relies
// on — a target that left for 10 s comes back with its id, a different-looking one does not take
// it, reach, one-to-one look-alikes, forgetting, without metadata, no invented rows, determinism;
// and the stage wired through the "reacquire" part of every configuration.
#include "tracker/reacquire_stage.h"

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "geometry/geodesy.h"
#include "tracker/configurations.h"

namespace skytrack::tracker {
namespace {

constexpr int kW = 640, kH = 480;
constexpr double kFps = 5;
const geometry::LocalFrame kOrigin(47.0, 8.0, 400.0);

// A scripted associator: Finish returns the rows it was given (each row of a detection copies
// that frame's detection box and score).
class ScriptedAssociator final : public Associator {
 public:
  explicit ScriptedAssociator(std::vector<TrackBox> rows) : rows_(std::move(rows)) {}
  std::string name() const override { return "scripted"; }
  void ProcessFrame(const FrameInput&) override {}
  std::vector<TrackBox> ConfirmedTracks() const override { return {}; }
  std::vector<TrackBox> Finish() override { return rows_; }
  std::map<std::string, double> Stats() const override { return {{"frames", 0}}; }

 private:
  std::vector<TrackBox> rows_;
};

// A one-number "look": the distance of two features is the difference of their values.
class LookAppearance final : public ReacquireAppearance {
 public:
  explicit LookAppearance(std::map<std::pair<int, int>, float> look) : look_(std::move(look)) {}
  std::string appearance_name() const override { return "look"; }
  void Describe(const FrameInput& frame, std::vector<AppearanceFeature>* f) const override {
    f->assign(frame.observations.size(), {});
    for (size_t i = 0; i < frame.observations.size(); ++i) {
      const auto it = look_.find({frame.context.frame, static_cast<int>(i)});
      if (it != look_.end()) (*f)[i].values = {it->second};
    }
  }
  bool Distance(const std::vector<AppearanceFeature>& a, const std::vector<AppearanceFeature>& b,
                double* d) const override {
    double best = 1e300;
    for (const auto& x : a)
      for (const auto& y : b)
        if (!x.values.empty() && !y.values.empty()) best = std::min(best, double(std::fabs(x.values[0] - y.values[0])));
    if (best == 1e300) return false;
    *d = best;
    return true;
  }
  std::map<std::pair<int, int>, float> look_;
};

// A camera 300 m above the origin looking straight down, hfov 90 degrees (fx = 320 px: about
// 0.94 m a pixel at the image centre).
FrameMetadata NadirRow(int frame) {
  FrameMetadata m;
  m.frame = frame;
  const geometry::Geodetic g = kOrigin.ToGeodetic({0, 0, 300});
  m.sensor_latitude_deg = g.latitude_deg;
  m.sensor_longitude_deg = g.longitude_deg;
  m.sensor_true_altitude_m = g.altitude_m;
  m.sensor_relative_elevation_deg = -90;
  m.sensor_hfov_deg = 90;
  m.sensor_vfov_deg = 73.74;
  m.frame_center_latitude_deg = 47.0;
  m.frame_center_longitude_deg = 8.0;
  m.frame_center_elevation_m = 400.0;
  return m;
}

// A scene script: per frame, detections (box centre, class, look); the rows of each scripted
// track are the detections it names.
struct Script {
  int frames = 0;
  bool metadata = false;
  // frame -> detections
  std::map<int, std::vector<Detection>> dets;
  std::map<std::pair<int, int>, float> look;
  std::vector<TrackBox> rows;
  std::vector<FrameMetadata> md;

  // A detection of `track` (the associator's id) centred at (u, v), with look `l`.
  void Add(int frame, int track, double u, double v, float l, int class_id = 1) {
    Detection d;
    d.frame = frame;
    d.box = {u - 5, v - 10, 10, 20};
    d.score = 0.9;
    d.class_id = class_id;
    look[{frame, static_cast<int>(dets[frame].size())}] = l;
    dets[frame].push_back(d);
    rows.push_back({frame, track, d.box, d.score, class_id});
  }
  // Track `track` seen on frames [from, to], moving from (u0, v) by du pixels a frame.
  void Walk(int track, int from, int to, double u0, double v, double du, float l, int class_id = 1) {
    for (int f = from; f <= to; ++f) Add(f, track, u0 + du * (f - from), v, l, class_id);
  }

  std::vector<TrackBox> Run(const ReacquireOptions& options = {}, bool with_appearance = true,
                            std::map<std::string, double>* stats = nullptr) {
    ReacquireStageSetup setup;
    setup.options = options;
    setup.calibration.path = "test-calibration.json";
    // llr = 4 - 8 d: the same look (d = 0) +4, a look 1 apart -4.
    setup.calibration.maps["look"] = {4, -8, 10, 0, 0};
    setup.calibration.maps["none"] = {0, 0, 10, 0, 0};
    LookAppearance appearance(look);
    setup.appearance = with_appearance ? &appearance : nullptr;
    if (metadata) setup.anchor = geometry::Geodetic{47.0, 8.0, 400.0};
    std::vector<TrackBox> sorted = rows;
    std::sort(sorted.begin(), sorted.end(), [](const TrackBox& a, const TrackBox& b) {
      return a.frame != b.frame ? a.frame < b.frame : a.id < b.id;
    });
    auto stage = MakeReacquiringAssociator(std::make_unique<ScriptedAssociator>(sorted), setup);
    md.clear();
    for (int f = 1; f <= frames; ++f) md.push_back(NadirRow(f));
    for (int f = 1; f <= frames; ++f) {
      FrameInput in;
      in.context.frame = f;
      in.context.t_s = (f - 1) / kFps;
      in.context.dt_s = 1 / kFps;
      in.context.image_width_px = kW;
      in.context.image_height_px = kH;
      in.context.metadata = metadata ? &md[size_t(f) - 1] : nullptr;
      for (const Detection& d : dets[f]) {
        Observation o;
        o.detection = d;
        o.index = static_cast<int>(in.observations.size());
        in.observations.push_back(o);
      }
      stage->ProcessFrame(in);
    }
    auto out = stage->Finish();
    if (stats) *stats = stage->Stats();
    return out;
  }
};

std::set<int> IdsOnFrames(const std::vector<TrackBox>& rows, int from, int to) {
  std::set<int> ids;
  for (const TrackBox& r : rows)
    if (r.frame >= from && r.frame <= to) ids.insert(r.id);
  return ids;
}

TEST(ReacquireStage, ATargetOutOfViewForTenSecondsComesBackWithItsId) {
  for (bool metadata : {true, false}) {
    Script s;
    s.frames = 90;
    s.metadata = metadata;
    // Walks right at 1 px a frame (about 4.7 m/s on the ground), gone for 10 s (50 frames), back
    // where its velocity took it; the associator gave it a new id 7.
    s.Walk(1, 1, 20, 200, 240, 1, 0.2f);
    s.Walk(7, 71, 90, 270, 240, 1, 0.2f);
    std::map<std::string, double> stats;
    const auto out = s.Run({}, true, &stats);
    EXPECT_EQ(IdsOnFrames(out, 71, 90), std::set<int>{1}) << "metadata " << metadata;
    EXPECT_EQ(out.size(), s.rows.size());  // nothing invented
    EXPECT_TRUE(IdsOnFrames(out, 21, 70).empty());
    EXPECT_EQ(stats.at("reacquire_matched"), 1);
    EXPECT_EQ(stats.at("reacquire_tracks_relabelled"), 1);
    EXPECT_EQ(stats.at("reacquire_rows_relabelled"), 20);
  }
}

TEST(ReacquireStage, ADifferentLookingTargetEnteringWhereItLeftDoesNotTakeIt) {
  Script s;
  s.frames = 90;
  s.metadata = true;
  s.Walk(1, 1, 20, 200, 240, 1, 0.2f);
  s.Walk(7, 71, 90, 270, 240, 1, 1.4f);  // a look 1.2 apart: llr 4 - 9.6
  std::map<std::string, double> stats;
  const auto out = s.Run({}, true, &stats);
  EXPECT_EQ(IdsOnFrames(out, 71, 90), std::set<int>{7});
  EXPECT_EQ(stats.at("reacquire_refused_by_threshold"), 1);
}

TEST(ReacquireStage, AWalkerCannotBeMatchedBeyondReach) {
  // Gone 5 s; back 300 px (about 280 m) to the right: beyond a walker's 8 m/s, though it looks the
  // same. A car may be that far.
  for (int class_id : {1, 3}) {
    Script s;
    s.frames = 60;
    s.metadata = true;
    s.Walk(1, 1, 20, 170, 240, 0, 0.2f, class_id);
    s.Walk(7, 46, 60, 470, 240, 0, 0.2f, class_id);
    std::map<std::string, double> stats;
    ReacquireOptions o;
    o.max_speed_vehicle_m_s = 60;
    o.spread_vehicle_m_s = 20;
    const auto out = s.Run(o, true, &stats);
    EXPECT_EQ(IdsOnFrames(out, 46, 60), std::set<int>{class_id == 1 ? 7 : 1}) << class_id;
    EXPECT_EQ(stats.at("reacquire_refused_by_gate"), class_id == 1 ? 1 : 0);
  }
}

TEST(ReacquireStage, TwoLookalikesReturningTogetherKeepTheirOwnIds) {
  // Two identical looks walking side by side 15 px (about 14 m) apart, lost on the same frame,
  // back together on the same frame where their velocities took them, each within reach of both
  // identities (the associator numbered them the other way round): assigned one-to-one, not
  // swapped, not both to one.
  Script s;
  s.frames = 70;
  s.metadata = true;
  s.Walk(1, 1, 20, 200, 200, 1, 0.5f);
  s.Walk(2, 1, 20, 200, 215, 1, 0.5f);
  s.Walk(9, 51, 70, 250, 215, 1, 0.5f);  // where 2 went
  s.Walk(8, 51, 70, 250, 200, 1, 0.5f);  // where 1 went
  std::map<std::string, double> stats;
  const auto out = s.Run({}, true, &stats);
  std::map<int, std::set<int>> id_at_v;
  for (const TrackBox& r : out) id_at_v[static_cast<int>(r.box.cy_px())].insert(r.id);
  EXPECT_EQ(id_at_v[200], std::set<int>{1});
  EXPECT_EQ(id_at_v[215], std::set<int>{2});
  EXPECT_EQ(stats.at("reacquire_refused_by_gate"), 0);  // the crossed pairs were in reach too
  EXPECT_EQ(stats.at("reacquire_matched"), 2);
}

TEST(ReacquireStage, IdentitiesAreForgottenByAgeAndByCapacity) {
  {
    Script s;
    s.frames = 90;
    s.metadata = true;
    s.Walk(1, 1, 20, 200, 240, 1, 0.2f);
    s.Walk(7, 71, 90, 270, 240, 1, 0.2f);
    ReacquireOptions o;
    o.max_absence_s = 5;  // gone 10 s
    std::map<std::string, double> stats;
    EXPECT_EQ(IdsOnFrames(s.Run(o, true, &stats), 71, 90), std::set<int>{7});
    EXPECT_EQ(stats.at("reacquire_forgotten_by_age"), 1);
  }
  {
    // Capacity 1: the identity seen longest ago (1) goes when 2 is stored.
    Script s;
    s.frames = 80;
    s.metadata = true;
    s.Walk(1, 1, 10, 100, 240, 0, 0.2f);
    s.Walk(2, 1, 20, 400, 240, 0, 0.9f);
    s.Walk(7, 61, 80, 100, 240, 0, 0.2f);
    ReacquireOptions o;
    o.capacity = 1;
    std::map<std::string, double> stats;
    EXPECT_EQ(IdsOnFrames(s.Run(o, true, &stats), 61, 80), std::set<int>{7});
    EXPECT_EQ(stats.at("reacquire_forgotten_by_capacity"), 1);
  }
}

TEST(ReacquireStage, ACandidateSeenWhileTheIdentityWasStillTrackedDoesNotTakeIt) {
  // Track 7 starts on the frame track 1 ends: two targets at once, never one id on one frame.
  Script s;
  s.frames = 40;
  s.metadata = true;
  s.Walk(1, 1, 20, 200, 240, 0, 0.2f);
  s.Walk(7, 20, 40, 205, 240, 0, 0.2f);
  const auto out = s.Run();
  EXPECT_EQ(IdsOnFrames(out, 21, 40), std::set<int>{7});
  std::set<std::pair<int, int>> seen;
  for (const TrackBox& r : out) EXPECT_TRUE(seen.insert({r.frame, r.id}).second);
}

TEST(ReacquireStage, AFalseAlarmCannotStealAnIdentity) {
  // Two detections are fewer than min_hits (3): never a candidate, and it leaves no identity.
  Script s;
  s.frames = 60;
  s.metadata = true;
  s.Walk(1, 1, 20, 200, 240, 0, 0.2f);
  s.Walk(5, 41, 42, 200, 240, 0, 0.2f);
  s.Walk(7, 51, 60, 200, 240, 0, 0.2f);
  const auto out = s.Run();
  EXPECT_EQ(IdsOnFrames(out, 41, 42), std::set<int>{5});
  EXPECT_EQ(IdsOnFrames(out, 51, 60), std::set<int>{1});
}

TEST(ReacquireStage, ATrackThatJumpsOnTheGroundIsCutAndItsTargetComesBackWithItsId) {
  // The associator's track 1 follows the walker (frames 1-20), then jumps 150 px (about 140 m)
  // to clutter for frames 21-40 (where a walker cannot go in 0.2 s), then back onto the walker,
  // where its velocity took it, for frames 61-80. The clutter piece gets an id of its own; the
  // walker's return re-acquires 1.
  Script s;
  s.frames = 80;
  s.metadata = true;
  s.Walk(1, 1, 20, 200, 240, 1, 0.2f);
  s.Walk(1, 21, 40, 450, 100, 0, 0.9f);
  s.Walk(1, 61, 80, 260, 240, 1, 0.2f);
  std::map<std::string, double> stats;
  const auto out = s.Run({}, true, &stats);
  EXPECT_EQ(IdsOnFrames(out, 1, 20), std::set<int>{1});
  const std::set<int> clutter = IdsOnFrames(out, 21, 40);
  ASSERT_EQ(clutter.size(), 1u);
  EXPECT_NE(*clutter.begin(), 1);
  EXPECT_EQ(IdsOnFrames(out, 61, 80), std::set<int>{1});
  EXPECT_EQ(stats.at("reacquire_tracks_split"), 1);
  EXPECT_EQ(out.size(), s.rows.size());
  // split_jumps off: the associator's track as it was.
  ReacquireOptions off;
  off.split_jumps = false;
  EXPECT_EQ(IdsOnFrames(s.Run(off), 1, 80), std::set<int>{1});
}

TEST(ReacquireStage, WithoutFeaturesThePairIsJudgedByKinematicsAlone) {
  Script s;
  s.frames = 60;
  s.metadata = false;
  s.Walk(1, 1, 20, 200, 240, 0, 0.2f);
  s.Walk(7, 41, 60, 202, 240, 0, 0.2f);
  EXPECT_EQ(IdsOnFrames(s.Run({}, false), 41, 60), std::set<int>{1});
}

TEST(ReacquireStage, SameInputGivesTheSameRows) {
  Script s;
  s.frames = 70;
  s.metadata = true;
  s.Walk(1, 1, 20, 200, 200, 1, 0.5f);
  s.Walk(2, 1, 20, 200, 215, 1, 0.5f);
  s.Walk(9, 51, 70, 250, 215, 1, 0.5f);
  s.Walk(8, 51, 70, 250, 200, 1, 0.5f);
  const auto a = s.Run(), b = s.Run();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].frame, b[i].frame);
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].box.x_px, b[i].box.x_px);
  }
}

TEST(ReacquireStage, ACalibrationFileIsCheckedWhole) {
  EXPECT_THROW(ReadReacquireCalibration("/nonexistent/reacquire.json"), InputError);
  const ReacquireCalibration shipped =
      ReadReacquireCalibration(DefaultModelsDir() + "/reacquire-calibration.json");
  for (const char* name : {"none", "ssd", "siamese", "siamese-attn"}) {
    ASSERT_TRUE(shipped.maps.count(name)) << name;
    EXPECT_LE(shipped.maps.at(name).b, 0) << name;
    EXPECT_GE(shipped.maps.at(name).threshold_llr, 0) << name;
  }
  EXPECT_THROW(CalibrationMapFor(shipped, "no-such-part"), InputError);
}

TEST(ReacquireStage, EveryConfigurationHasTheReacquirePart) {
  for (const std::string& name : ListConfigurations()) {
    const auto parts = FindConfiguration(name)->Parts();
    EXPECT_EQ(parts.back(), "reacquire") << name;
  }
  TrackerSetup off;
  off.settings.push_back({"reacquire.enabled", "false", {"--set", 0, 0}});
  EXPECT_NO_THROW(ResolveTracker("mht-ekf", off));
  TrackerSetup bad;
  bad.settings.push_back({"reacquire.max_absence_s", "-1", {"--set", 0, 0}});
  EXPECT_THROW(ResolveTracker("mht-ekf", bad), InputError);
}

}  // namespace
}  // namespace skytrack::tracker
