#include "learn/reacquire_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <iostream>
#include <memory>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "learn/calibration.h"
#include "learn/tracklets_io.h"
#include "sim/pipeline/random.h"
#include "tracker/configurations.h"
#include "tracker/reacquire_appearance.h"
#include "tracker/reacquire_stage.h"
#include "tracker/sequence.h"

namespace skytrack::learn {
namespace {

using tracker::AppearanceFeature;
using tracker::LostIdentity;
using tracker::NewTrack;
using tracker::ReacquireSample;

// One simulated absence (header comment): the identities lost at t0 and the candidates back after
// the gap, without features; the distance of every (candidate, identity) pair per appearance.
struct Event {
  bool test = false;
  double now_s = 0;
  std::vector<LostIdentity> identities;  // id = entity id
  std::vector<NewTrack> candidates;      // key = entity id
  std::vector<std::map<std::pair<long, int>, double>> distance;  // [appearance][(key, id)]
};

// The appearance llr of an event's pair: the map of the distance (0 without one).
class LookupScorer final : public tracker::AppearanceScorer {
 public:
  LookupScorer(const std::map<std::pair<long, int>, double>* distance, double a, double b, double max_abs)
      : distance_(distance), a_(a), b_(b), max_abs_(max_abs) {}
  double Llr(const NewTrack& t, const LostIdentity& l) const override {
    if (!distance_) return 0;
    const auto it = distance_->find({t.key, l.id});
    if (it == distance_->end() || !std::isfinite(it->second)) return 0;
    return std::clamp(a_ + b_ * it->second, -max_abs_, max_abs_);
  }

 private:
  const std::map<std::pair<long, int>, double>* distance_;
  double a_, b_, max_abs_;
};

struct EntityTrack {
  int id = 0;
  std::vector<ReacquireSample> samples;
  std::vector<std::vector<AppearanceFeature>> features;  // [appearance][sample]
};

// The comparator of a visual part with its resolved default options (a configuration that has it).
std::unique_ptr<tracker::SignatureComparator> BuildVisual(const std::string& part,
                                                          const std::string& models_dir,
                                                          const tracker::TrackerContext& ctx) {
  for (const std::string& name : tracker::ListConfigurations()) {
    const tracker::TrackerSpec* spec = tracker::FindConfiguration(name);
    if (spec->visual != part) continue;
    tracker::TrackerSetup setup;
    setup.models_dir = models_dir;
    const tracker::ResolvedTracker r = tracker::ResolveTracker(name, setup);
    tracker::PartContext pc;
    pc.tracker = &ctx;
    pc.configuration = name;
    pc.models_dir = r.models_dir;
    auto c = tracker::FindPart(part)->make_comparator(r.options.at(part), pc);
    if (!c->reacquire_appearance())
      throw InputError({"--appearance", 0, 0}, "--appearance", part, "this visual part has no appearance for re-acquisition");
    return c;
  }
  throw InputError({"--appearance", 0, 0}, "--appearance", part,
                   "no configuration has this visual part (see skytrack trackers)");
}

// Weighted logistic regression y ~ sigmoid(offset + a + b x) (the offset: the pair's kinematic
// llr, weight 1 as in the store's score, so a + b x is the appearance llr given the kinematics),
// classes weighted equally; Newton steps on a standardised x.
void FitLogistic(const std::vector<double>& x, const std::vector<double>& offset,
                 const std::vector<int>& y, double* a, double* b) {
  double npos = 0, nneg = 0, mean = 0;
  for (size_t i = 0; i < x.size(); ++i) (y[i] ? npos : nneg) += 1, mean += x[i];
  if (npos == 0 || nneg == 0) {  // no evidence either way: no appearance term
    *a = *b = 0;
    return;
  }
  mean /= double(x.size());
  double var = 0;
  for (double v : x) var += (v - mean) * (v - mean);
  const double sd = std::sqrt(var / double(x.size())) > 1e-12 ? std::sqrt(var / double(x.size())) : 1.0;
  const double wpos = 0.5 / npos, wneg = 0.5 / nneg;
  double p0 = 0, p1 = 0;  // on z = (x - mean) / sd
  for (int it = 0; it < 100; ++it) {
    double g0 = 0, g1 = 0, h00 = 0, h01 = 0, h11 = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      const double z = (x[i] - mean) / sd;
      const double p = 1.0 / (1.0 + std::exp(-(offset[i] + p0 + p1 * z)));
      const double w = y[i] ? wpos : wneg;
      const double r = (y[i] ? 1.0 : 0.0) - p;
      g0 += w * r;
      g1 += w * r * z;
      const double h = w * p * (1 - p);
      h00 += h, h01 += h * z, h11 += h * z * z;
    }
    // A tiny ridge keeps a separable set finite.
    h00 += 1e-6, h11 += 1e-6;
    const double det = h00 * h11 - h01 * h01;
    if (!(det > 0)) break;
    const double d0 = (h11 * g0 - h01 * g1) / det, d1 = (-h01 * g0 + h00 * g1) / det;
    p0 += d0, p1 += d1;
    if (std::fabs(d0) + std::fabs(d1) < 1e-10) break;
  }
  *b = p1 / sd;
  *a = p0 - p1 * mean / sd;
}

double Clamp(double v, double m) { return std::clamp(v, -m, m); }

}  // namespace

ReacquireCalibrationResult CalibrateReacquire(const ReacquireCalibrationOptions& o_in) {
  ReacquireCalibrationOptions o = o_in;
  std::string error;
  if (!o.reacquire.IsValid(&error)) throw std::invalid_argument("reacquire options: " + error);
  const TrackletDataset dataset(o.data_dir);
  const size_t na = o.appearances.size();
  std::vector<Event> events;
  ReacquireCalibrationResult result;
  const Split splits[] = {Split::kTrain, Split::kValidation, Split::kTest};
  long seq_index = 0;
  for (Split split : splits) {
    for (const TrackletSequence& seq : dataset.Load(split)) {
      ++seq_index;
      (split == Split::kTest ? result.sequences_held_out : result.sequences_fit) += 1;
      const tracker::SequenceReader reader(seq.dir());
      if (!reader.has_images())
        throw InputError(seq.dir(), "no img1/: make the dataset with skytrack dataset tracklets --images");
      if (o.progress) std::cerr << "calibrate-reacquire: " << seq.name() << " (" << ToString(split) << ")\n";
      tracker::TrackerContext ctx;
      ctx.info = reader.info();
      ctx.has_metadata = reader.has_metadata();
      ctx.first_metadata = reader.has_metadata() ? &reader.metadata().front() : nullptr;
      std::vector<std::unique_ptr<tracker::SignatureComparator>> visual;
      for (const std::string& a : o.appearances) visual.push_back(BuildVisual(a, o.models_dir, ctx));
      std::optional<geometry::Geodetic> anchor;
      if (ctx.first_metadata && std::isfinite(ctx.first_metadata->frame_center_latitude_deg))
        anchor = geometry::Geodetic{ctx.first_metadata->frame_center_latitude_deg,
                                    ctx.first_metadata->frame_center_longitude_deg,
                                    ctx.first_metadata->frame_center_elevation_m};
      tracker::FootProjector projector(anchor);
      std::map<int, EntityTrack> entities;
      std::vector<std::vector<AppearanceFeature>> frame_features(na);
      for (int f = 1; f <= reader.num_frames(); ++f) {
        const tracker::FrameInput in = reader.ReadFrame(f);
        for (size_t k = 0; k < na; ++k) {
          visual[k]->BeginFrame(in);
          visual[k]->reacquire_appearance()->Describe(in, &frame_features[k]);
        }
        const auto& dets = seq.detections()[size_t(f) - 1];
        for (size_t i = 0; i < dets.size() && i < in.observations.size(); ++i) {
          if (dets[i].entity <= 0) continue;
          EntityTrack& e = entities[dets[i].entity];
          e.id = dets[i].entity;
          if (e.features.empty()) e.features.resize(na);
          const ReacquireSample s = tracker::SampleOf(dets[i].detection, in.context, &projector);
          e.samples.push_back(s);
          for (size_t k = 0; k < na; ++k) e.features[k].push_back(frame_features[k][i]);
        }
      }
      // Events: every event_spacing_s, all entities in view are lost at t0 and looked for again
      // after a gap.
      std::seed_seq seeds{uint32_t(o.seed), uint32_t(o.seed >> 32), uint32_t(seq_index), 0x4eac9u};
      sim::pipeline::Rng rng(seeds);
      const size_t min_hits = static_cast<size_t>(o.reacquire.min_hits);
      auto with_features = [&](const EntityTrack& e, size_t begin, size_t end, size_t k) {
        std::vector<ReacquireSample> v(e.samples.begin() + long(begin), e.samples.begin() + long(end));
        for (size_t i = 0; i < v.size(); ++i) v[i].feature = k < na ? &e.features[k][begin + i] : nullptr;
        return v;
      };
      const double t_end = (reader.num_frames() - 1) / reader.info().frame_rate_hz;
      for (double t0 = 2.0; t0 + o.min_gap_s < t_end; t0 += o.event_spacing_s) {
        const double gap = o.min_gap_s + (o.max_gap_s - o.min_gap_s) * sim::pipeline::Uniform01(rng);
        const double t_return = t0 + gap;
        if (t_return >= t_end) continue;
        Event ev;
        ev.test = split == Split::kTest;
        ev.distance.resize(na);
        // Per entity: its lost identity (index of its last sample <= t0 + 1) and its candidate (first
        // index at or after t_return), per appearance for the features.
        std::map<int, size_t> lost_end, cand_begin;
        for (const auto& [id, e] : entities) {
          size_t n = 0;
          while (n < e.samples.size() && e.samples[n].t_s <= t0) ++n;
          if (n >= min_hits && e.samples[n - 1].t_s >= t0 - o.in_view_s) lost_end[id] = n;
          size_t j = n;
          while (j < e.samples.size() && e.samples[j].t_s < t_return) ++j;
          if (j + min_hits <= e.samples.size() &&
              e.samples[j + min_hits - 1].t_s - e.samples[j].t_s <= o.max_candidate_span_s)
            cand_begin[id] = j;
        }
        if (lost_end.empty() || cand_begin.empty()) continue;
        for (const auto& [id, n] : lost_end) {
          LostIdentity l = tracker::LostIdentityOf(id, with_features(entities.at(id), 0, n, na), o.reacquire);
          ev.identities.push_back(std::move(l));
        }
        double now = 0;
        for (const auto& [id, j] : cand_begin) {
          NewTrack c = tracker::NewTrackOf(id, with_features(entities.at(id), j, j + min_hits, na), o.reacquire);
          now = std::max(now, entities.at(id).samples[j + min_hits - 1].t_s);
          ev.candidates.push_back(std::move(c));
        }
        ev.now_s = now;
        for (size_t k = 0; k < na; ++k) {
          const tracker::ReacquireAppearance* app = visual[k]->reacquire_appearance();
          for (const auto& [idc, j] : cand_begin) {
            const NewTrack c = tracker::NewTrackOf(idc, with_features(entities.at(idc), j, j + min_hits, k), o.reacquire);
            for (const auto& [idl, n] : lost_end) {
              const LostIdentity l = tracker::LostIdentityOf(idl, with_features(entities.at(idl), 0, n, k), o.reacquire);
              double d = std::nan("");
              if (!app->Distance(l.gallery, c.features, &d)) d = std::nan("");
              ev.distance[k][{idc, idl}] = d;
            }
          }
        }
        events.push_back(std::move(ev));
      }
    }
  }
  // Per appearance ("none" first: kinematics only): the map from the fit events' pairs in the
  // gate, then the threshold by replaying each event through an IdentityStore.
  std::vector<std::string> names = {"none"};
  for (const std::string& a : o.appearances) names.push_back(a);
  std::vector<double> grid;
  for (double t = 0; t <= 15.0 + 1e-9; t += 0.25) grid.push_back(t);
  const std::vector<double> margins = {0, 0.01, 0.25, 0.5, 1, 1.5, 2, 3, 4, 6, 8};
  for (size_t n = 0; n < names.size(); ++n) {
    const std::string& name = names[n];
    const std::map<std::pair<long, int>, double>* none = nullptr;
    auto dist_of = [&](const Event& ev) { return n > 0 ? &ev.distance[n - 1] : none; };
    // Pairs in the gate (class, reach), both splits.
    struct Pair {
      bool same, test;
      double kinematic, distance;
    };
    std::vector<Pair> pairs;
    for (const Event& ev : events)
      for (const NewTrack& c : ev.candidates)
        for (const LostIdentity& l : ev.identities) {
          if (c.class_id != l.class_id) continue;
          double k = 0;
          if (!tracker::ReacquireKinematics(o.reacquire, l, c, &k)) continue;
          double d = std::nan("");
          if (const auto* m = dist_of(ev)) d = m->at({c.key, l.id});
          pairs.push_back({c.key == l.id, ev.test, k, d});
        }
    double a = 0, b = 0;
    if (n > 0) {
      std::vector<double> x, offset;
      std::vector<int> y;
      for (const Pair& p : pairs)
        if (!p.test && std::isfinite(p.distance))
          x.push_back(p.distance), offset.push_back(p.kinematic), y.push_back(p.same ? 1 : 0);
      FitLogistic(x, offset, y, &a, &b);
      b = std::min(b, 0.0);
    }
    // Replays at threshold t: counts of one split.
    auto replay = [&](double t, double margin, bool test) {
      ReacquireReplayFigures f;
      tracker::ReacquireOptions ro = o.reacquire;
      ro.threshold_llr = t;
      ro.margin_llr = margin;
      for (const Event& ev : events) {
        if (ev.test != test) continue;
        ++f.events;
        tracker::IdentityStore store(ro);
        for (const LostIdentity& l : ev.identities) store.Add(l);
        std::map<long, bool> returning;
        for (const NewTrack& c : ev.candidates) {
          returning[c.key] = store.Contains(int(c.key));
          f.returning += returning[c.key] ? 1 : 0;
          f.new_targets += returning[c.key] ? 0 : 1;
        }
        const LookupScorer scorer(dist_of(ev), a, b, o.max_abs_llr);
        for (const tracker::ReacquireMatch& m : store.Match(ev.candidates, ev.now_s, scorer)) {
          if (m.id == m.track_key) ++f.correct;
          else if (returning.at(m.track_key)) ++f.swapped;
          else ++f.new_taken;
        }
      }
      const long made = f.correct + f.swapped + f.new_taken;
      f.precision = made ? double(f.correct) / double(made) : 1.0;
      f.recall = f.returning ? double(f.correct) / double(f.returning) : 0.0;
      return f;
    };
    // The (threshold, margin) of the largest net gain (right - wrong re-acquisitions: a false
    // and a missed one cost the same) among those of precision >= min_precision (ties: the smaller
    // threshold, then the smaller margin); none: the largest of both.
    double threshold = grid.back(), margin = margins.back();
    long best_net = std::numeric_limits<long>::min();
    for (double t : grid)
      for (double m : margins) {
        const ReacquireReplayFigures f = replay(t, m, false);
        const long net = f.correct - f.swapped - f.new_taken;
        if (f.precision >= o.min_precision && net > best_net)
          threshold = t, margin = m, best_net = net;
      }
    // An appearance that does not beat kinematics alone on the fit events is not used: its map
    // becomes "none"'s (a = b = 0, the same threshold and margin).
    result.net[name] = best_net;
    if (n > 0 && best_net <= result.net.at("none")) {
      a = b = 0;
      threshold = result.threshold.at("none");
      margin = result.margin.at("none");
      result.appearance_unused.push_back(name);
    }
    result.a[name] = a;
    result.b[name] = b;
    result.threshold[name] = threshold;
    result.margin[name] = margin;
    for (bool test : {false, true}) {
      ReacquirePairFigures f;
      std::vector<std::pair<double, int>> app, tot;
      for (const Pair& p : pairs) {
        if (p.test != test) continue;
        (p.same ? f.positives : f.negatives) += 1;
        const double s = p.kinematic + (std::isfinite(p.distance) ? Clamp(a + b * p.distance, o.max_abs_llr) : 0);
        tot.push_back({s, p.same ? 1 : 0});
        if (std::isfinite(p.distance)) app.push_back({-p.distance, p.same ? 1 : 0});
      }
      f.auc_appearance = n > 0 ? PairAuc(app) : 0.5;
      f.auc_total = PairAuc(tot);
      f.replay = replay(threshold, margin, test);
      (test ? result.held_out : result.fit)[name] = f;
    }
  }
  return result;
}

nlohmann::json ReacquireCalibrationJson(const ReacquireCalibrationOptions& o,
                                        const ReacquireCalibrationResult& r,
                                        const nlohmann::json& card) {
  nlohmann::json j;
  j["format"] = "skytrack-reacquire-calibration";
  j["version"] = 1;
  for (const auto& [name, a] : r.a) {
    j["maps"][name] = {{"a", a},
                       {"b", r.b.at(name)},
                       {"max_abs_llr", o.max_abs_llr},
                       {"threshold_llr", r.threshold.at(name)},
                       {"margin_llr", r.margin.at(name)}};
  }
  nlohmann::json c = card;
  auto fig = [](const ReacquirePairFigures& f) {
    return nlohmann::json{{"pairs_in_gate_same", f.positives},
                          {"pairs_in_gate_different", f.negatives},
                          {"auc_appearance", f.auc_appearance},
                          {"auc_total", f.auc_total},
                          {"events", f.replay.events},
                          {"candidates_returning", f.replay.returning},
                          {"candidates_new", f.replay.new_targets},
                          {"reacquired_right", f.replay.correct},
                          {"reacquired_swapped", f.replay.swapped},
                          {"new_target_took_an_identity", f.replay.new_taken},
                          {"precision", f.replay.precision},
                          {"recall", f.replay.recall}};
  };
  for (const auto& [name, f] : r.fit) c["fit_figures"][name] = fig(f);
  for (const auto& [name, f] : r.held_out) c["held_out_figures"][name] = fig(f);
  c["sequences_fit"] = r.sequences_fit;
  c["fit_net_gain"] = r.net;
  c["appearance_not_used"] = r.appearance_unused;
  c["sequences_held_out"] = r.sequences_held_out;
  c["events"] = {{"event_spacing_s", o.event_spacing_s},
                 {"gap_s", {o.min_gap_s, o.max_gap_s}},
                 {"in_view_s", o.in_view_s},
                 {"max_candidate_span_s", o.max_candidate_span_s},
                 {"seed", o.seed}};
  c["threshold_rule"] =
      "the threshold (0, 0.25, ..., 15) and margin (0: off, 0.01, 0.25, 0.5, 1, 1.5, 2, 3, 4, 6, 8) with the "
      "largest net gain (right minus wrong re-acquisitions) when the fit split's events are "
      "replayed through the identity store, among those whose re-acquisitions are right at least "
      "min_precision of the time (ties: the smaller threshold, then margin)";
  c["min_precision"] = o.min_precision;
  j["card"] = c;
  return j;
}

}  // namespace skytrack::learn
