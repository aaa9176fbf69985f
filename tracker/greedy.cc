#include "tracker/greedy.h"

#include <algorithm>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "tracker/counters.h"
#include "tracker/hypothesiser.h"

namespace skytrack::tracker {
namespace {

struct Track {
  long serial = 0;  // creation order
  std::unique_ptr<SignatureState> state;
  int hits = 0;
  int misses = 0;  // consecutive
  std::vector<TrackBox> rows;     // frames with a detection (and bridged predictions)
  std::vector<TrackBox> pending;  // predicted boxes of the current miss run
};

class GreedyAssociator final : public Associator {
 public:
  GreedyAssociator(const GreedyOptions& options, std::unique_ptr<SignatureComparator> scorer)
      : options_(options), scorer_(std::move(scorer)), hypothesiser_(scorer_.get()) {}

  std::string name() const override { return "greedy-" + scorer_->name(); }

  void ProcessFrame(const FrameInput& frame) override {
    ++frames_;
    const FrameContext& ctx = frame.context;
    frame_ = ctx.frame;
    const auto& obs = frame.observations;
    detections_ += static_cast<long>(obs.size());
    // 1-2. Predict, gate and score (the shared step, hypothesiser.h).
    states_.clear();
    for (auto& t : live_) states_.push_back(t.state.get());
    hypothesiser_.Hypothesise(frame, states_, &gated_);
    struct Pair {
      double llr;
      size_t track, det;
    };
    std::vector<Pair> pairs;
    pairs.reserve(gated_.size());
    for (const GatedPair& g : gated_)
      pairs.push_back({g.score.llr(), static_cast<size_t>(g.state), static_cast<size_t>(g.observation)});
    gated_pairs_ += static_cast<long>(pairs.size());
    // 3. Greedy by decreasing llr; live_ is in creation order, so ties favour older tracks.
    std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
      return std::tie(b.llr, a.track, a.det) < std::tie(a.llr, b.track, b.det);
    });
    std::vector<int> det_of_track(live_.size(), -1);
    std::vector<bool> det_used(obs.size(), false);
    for (const Pair& p : pairs) {
      if (det_of_track[p.track] >= 0 || det_used[p.det]) continue;
      det_of_track[p.track] = static_cast<int>(p.det);
      det_used[p.det] = true;
      ++assignments_;
    }
    // 4. Update or miss; end tracks past max_misses.
    std::vector<Track> still_live;
    still_live.reserve(live_.size() + obs.size());
    for (size_t i = 0; i < live_.size(); ++i) {
      Track& t = live_[i];
      if (det_of_track[i] >= 0) {
        const Observation& o = obs[det_of_track[i]];
        t.state = scorer_->Update(*t.state, o, ctx);
        ++t.hits;
        t.misses = 0;
        t.rows.insert(t.rows.end(), t.pending.begin(), t.pending.end());
        t.pending.clear();
        t.rows.push_back({ctx.frame, 0, o.detection.box, o.detection.score, o.detection.class_id});
        still_live.push_back(std::move(t));
        continue;
      }
      scorer_->Miss(*t.state, ctx);
      ++t.misses;
      if (t.misses > options_.max_misses) {
        Retire(std::move(t));
        continue;
      }
      BoundingBox b;
      if (options_.output_predicted_on_miss && scorer_->OutputBox(*t.state, &b))
        t.pending.push_back({ctx.frame, 0, b, 0.0});
      still_live.push_back(std::move(t));
    }
    // 5. New tracks from unassigned detections, in detection order.
    for (size_t j = 0; j < obs.size(); ++j) {
      if (det_used[j]) continue;
      Track t;
      t.serial = next_serial_++;
      t.state = scorer_->Initiate(obs[j], ctx);
      t.hits = 1;
      t.rows.push_back(
          {ctx.frame, 0, obs[j].detection.box, obs[j].detection.score, obs[j].detection.class_id});
      still_live.push_back(std::move(t));
    }
    live_ = std::move(still_live);
  }

  std::vector<TrackBox> Finish() override {
    for (auto& t : live_) Retire(std::move(t));
    live_.clear();
    std::sort(done_.begin(), done_.end(),
              [](const Track& a, const Track& b) { return a.serial < b.serial; });
    std::vector<TrackBox> out;
    int id = 0;
    for (const Track& t : done_) {
      ++id;
      for (TrackBox r : t.rows) {
        r.id = id;
        out.push_back(r);
      }
    }
    tracks_output_ = id;
    done_.clear();
    std::sort(out.begin(), out.end(), [](const TrackBox& a, const TrackBox& b) {
      return std::tie(a.frame, a.id) < std::tie(b.frame, b.id);
    });
    return out;
  }

  // Live tracks with at least min_hits detections; id = creation order + 1 (Finish numbers only
  // the output tracks).
  std::vector<TrackBox> ConfirmedTracks() const override {
    std::vector<TrackBox> out;
    for (const Track& t : live_) {
      if (t.hits < options_.min_hits) continue;
      TrackBox r;
      if (t.misses == 0) {
        r = t.rows.back();
      } else {
        BoundingBox b;
        if (!scorer_->PredictedBox(*t.state, &b)) continue;
        r = {frame_, 0, b, 0.0, t.rows.back().class_id};
      }
      r.frame = frame_;
      r.id = static_cast<int>(t.serial + 1);
      r.class_id = t.rows.back().class_id;
      out.push_back(r);
    }
    return out;
  }

  std::map<std::string, double> Stats() const override {
    std::map<std::string, double> s;
    s["frames"] = static_cast<double>(frames_);
    s["tracks_started"] = static_cast<double>(next_serial_);
    s["tracks_output"] = static_cast<double>(tracks_output_);
    s["tracks_alive"] = static_cast<double>(live_.size());
    s["detections"] = static_cast<double>(detections_);
    s["assignments"] = static_cast<double>(assignments_);
    s["gated_pairs"] = static_cast<double>(gated_pairs_);
    MergeCounters(ScoringCounters(hypothesiser_.counters(), *scorer_), &s);
    return s;
  }

 private:
  // A track leaves the live set: keep it for output when it was confirmed (min_hits).
  void Retire(Track&& t) {
    t.pending.clear();
    t.state.reset();
    if (t.hits >= options_.min_hits) done_.push_back(std::move(t));
  }

  GreedyOptions options_;
  std::unique_ptr<SignatureComparator> scorer_;
  std::vector<Track> live_;  // creation order
  std::vector<Track> done_;
  long next_serial_ = 0;
  long frames_ = 0, detections_ = 0, assignments_ = 0, gated_pairs_ = 0;
  long tracks_output_ = 0;
  int frame_ = 0;  // the last frame processed
  Hypothesiser hypothesiser_;           // predict / gate / score, on scorer_
  std::vector<SignatureState*> states_;  // live_'s states, this frame
  std::vector<GatedPair> gated_;
};

}  // namespace

const OptionTable<GreedyOptions>& GreedyOptionTable() {
  using O = GreedyOptions;
  static const auto t = OptionTable<O>()
      .Int("max_misses", &O::max_misses, OptionRange::Closed(0, 1000),
           "missed frames a track survives; it ends on the next one")
      .Int("min_hits", &O::min_hits, OptionRange::Closed(1, 1000),
           "detections a track needs to be output")
      .Bool("output_predicted_on_miss", &O::output_predicted_on_miss,
            "also output the predicted box on bridged missed frames (confidence 0)");
  return t;
}

bool GreedyOptions::IsValid(std::string* error) const {
  return GreedyOptionTable().Check(*this, error);
}

std::unique_ptr<Associator> MakeGreedyAssociator(const GreedyOptions& options,
                                                 std::unique_ptr<SignatureComparator> scorer) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("GreedyOptions: " + error);
  if (!scorer) throw std::invalid_argument("MakeGreedyAssociator: scorer is null");
  return std::make_unique<GreedyAssociator>(options, std::move(scorer));
}

}  // namespace skytrack::tracker
