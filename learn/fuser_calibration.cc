#include "learn/fuser_calibration.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "learn/calibration.h"
#include "learn/tracklets_io.h"
#include "tracker/configurations.h"
#include "tracker/parts.h"
#include "tracker/sequence.h"

namespace skytrack::learn {
namespace {

constexpr int kParams = 1 + 2 * tracker::kFusionFeatures;

// x = (1, llr_k phi, llr_v phi).
Eigen::Matrix<double, kParams, 1> Row(const FusionPair& p) {
  const auto phi = tracker::FusionFeatures(p.conditions);
  Eigen::Matrix<double, kParams, 1> x;
  x(0) = 1;
  for (int j = 0; j < tracker::kFusionFeatures; ++j) {
    x(1 + j) = p.llr_kinematic * phi[size_t(j)];
    x(1 + tracker::kFusionFeatures + j) = p.llr_visual * phi[size_t(j)];
  }
  return x;
}


// The comparator of one part of `configuration` with the configuration's resolved options.
std::unique_ptr<tracker::SignatureComparator> BuildPart(const tracker::ResolvedTracker& r,
                                                        const std::string& part,
                                                        const tracker::TrackerContext& ctx) {
  tracker::PartContext pc;
  pc.tracker = &ctx;
  pc.configuration = r.spec->name;
  pc.models_dir = r.models_dir;
  return tracker::FindPart(part)->make_comparator(r.options.at(part), pc);
}

struct Walk {
  std::unique_ptr<tracker::SignatureState> kinematic, visual;
  int misses = 0;
};

// The pairs of one sequence.
void CollectPairs(const TrackletSequence& seq, const tracker::ResolvedTracker& r,
                  const FuserCalibrationOptions& o, uint64_t stream, std::vector<FusionPair>* out) {
  const tracker::SequenceReader reader(seq.dir());
  if (!reader.has_images())
    throw InputError(seq.dir(), "no img1/: make the dataset with skytrack dataset tracklets --images");
  tracker::TrackerContext ctx;
  ctx.info = reader.info();
  ctx.has_metadata = reader.has_metadata();
  ctx.first_metadata = reader.has_metadata() ? &reader.metadata().front() : nullptr;
  auto kin = BuildPart(r, r.spec->kinematic, ctx);
  auto vis = BuildPart(r, r.spec->visual, ctx);
  std::seed_seq seeds{uint32_t(o.seed), uint32_t(o.seed >> 32), uint32_t(stream), 0xf05e2u};
  std::mt19937_64 rng(seeds);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::map<int, Walk> walks;  // by entity, ascending (deterministic order)
  const FrameMetadata* previous = nullptr;
  std::optional<FrameMetadata> previous_row;
  for (int f = 1; f <= reader.num_frames(); ++f) {
    const tracker::FrameInput in = reader.ReadFrame(f);
    kin->BeginFrame(in);
    vis->BeginFrame(in);
    const double turn = tracker::CameraTurnDeg(previous, in.context.metadata);
    if (in.context.metadata) {
      previous_row = *in.context.metadata;
      previous = &*previous_row;
    } else {
      previous = nullptr;
    }
    const auto& dets = seq.detections()[size_t(f) - 1];
    const size_t n_obs = std::min(dets.size(), in.observations.size());
    std::map<int, int> own;  // entity -> its detection this frame
    for (size_t i = 0; i < n_obs; ++i)
      if (dets[i].entity > 0 && !own.count(dets[i].entity)) own[dets[i].entity] = int(i);
    // Predict every walk, compare with its own detection and some others.
    std::vector<tracker::SignatureState*> ks, vs;
    std::vector<int> entity_of;
    for (auto& [e, w] : walks) {
      ks.push_back(w.kinematic.get());
      vs.push_back(w.visual.get());
      entity_of.push_back(e);
    }
    kin->PredictBatch(ks, in.context);
    vis->PredictBatch(vs, in.context);
    std::vector<tracker::ComparePair> pairs;
    std::vector<char> same;
    for (size_t s = 0; s < entity_of.size(); ++s) {
      const auto it = own.find(entity_of[s]);
      if (it != own.end()) {
        pairs.push_back({int(s), it->second});
        same.push_back(1);
      }
      std::vector<int> others;
      for (size_t i = 0; i < n_obs; ++i)
        if (it == own.end() || int(i) != it->second) others.push_back(int(i));
      std::shuffle(others.begin(), others.end(), rng);
      if (int(others.size()) > o.max_others) others.resize(size_t(o.max_others));
      std::sort(others.begin(), others.end());
      for (int i : others) {
        pairs.push_back({int(s), i});
        same.push_back(0);
      }
    }
    if (!pairs.empty()) {
      std::vector<const tracker::SignatureState*> kc(ks.begin(), ks.end()), vc(vs.begin(), vs.end());
      std::vector<tracker::Score> kscore, vscore;
      kin->CompareBatch(kc, in.observations, pairs, in.context, &kscore);
      std::vector<tracker::ComparePair> gated;
      std::vector<size_t> at;
      for (size_t k = 0; k < pairs.size(); ++k) {
        if (!kscore[k].in_gate || !std::isfinite(kscore[k].llr())) continue;
        gated.push_back(pairs[k]);
        at.push_back(k);
      }
      if (!gated.empty()) vis->CompareBatch(vc, in.observations, gated, in.context, &vscore);
      for (size_t g = 0; g < gated.size(); ++g) {
        const size_t k = at[g];
        if (!std::isfinite(vscore[g].llr())) continue;
        FusionPair p;
        p.same = same[k] != 0;
        p.llr_kinematic = kscore[k].llr();
        p.llr_visual = vscore[g].llr();
        p.conditions.box_height_px = in.observations[size_t(gated[g].observation)].detection.box.h_px;
        p.conditions.frames_since_update = walks.at(entity_of[size_t(gated[g].state)]).misses;
        p.conditions.camera_turn_deg = turn;
        out->push_back(p);
      }
    }
    // Update with the own detection (unless dropped), else miss; end long gaps; start new walks.
    for (auto it = walks.begin(); it != walks.end();) {
      Walk& w = it->second;
      const auto d = own.find(it->first);
      if (d != own.end() && unit(rng) >= o.drop_probability) {
        const tracker::Observation& obs = in.observations[size_t(d->second)];
        w.kinematic = kin->Update(*w.kinematic, obs, in.context);
        w.visual = vis->Update(*w.visual, obs, in.context);
        w.misses = 0;
      } else {
        kin->Miss(*w.kinematic, in.context);
        vis->Miss(*w.visual, in.context);
        ++w.misses;
      }
      it = w.misses > o.max_misses ? walks.erase(it) : std::next(it);
    }
    for (const auto& [e, i] : own) {
      if (walks.count(e)) continue;
      const tracker::Observation& obs = in.observations[size_t(i)];
      Walk w;
      w.kinematic = kin->Initiate(obs, in.context);
      w.visual = vis->Initiate(obs, in.context);
      walks.emplace(e, std::move(w));
    }
  }
}

}  // namespace

tracker::AdaptiveFusionWeights FitFusionWeights(const std::vector<FusionPair>& pairs,
                                                double* intercept) {
  double npos = 0, nneg = 0;
  for (const FusionPair& p : pairs) (p.same ? npos : nneg) += 1;
  if (npos == 0 || nneg == 0)
    throw std::invalid_argument("FitFusionWeights: needs same and other pairs");
  const double wpos = 0.5 / npos, wneg = 0.5 / nneg;
  std::vector<Eigen::Matrix<double, kParams, 1>> x;
  x.reserve(pairs.size());
  for (const FusionPair& p : pairs) x.push_back(Row(p));
  const double ridge = 1e-6;
  using Vec = Eigen::Matrix<double, kParams, 1>;
  const auto loss = [&](const Vec& beta) {
    double l = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      const double z = x[i].dot(beta);
      // log(1 + exp(-y z)) stably, y in {+1, -1}
      const double m = pairs[i].same ? -z : z;
      l += (pairs[i].same ? wpos : wneg) * (m > 0 ? m + std::log1p(std::exp(-m)) : std::log1p(std::exp(m)));
    }
    return l + 0.5 * ridge * beta.squaredNorm();
  };
  // Start at the 50/50 fuser: llr_fused = 0.5 llr_k + 0.5 llr_v.
  Vec beta = Vec::Zero();
  beta(1) = 0.5;
  beta(1 + tracker::kFusionFeatures) = 0.5;
  double current = loss(beta);
  for (int it = 0; it < 100; ++it) {
    Vec g = ridge * beta;
    Eigen::Matrix<double, kParams, kParams> h =
        ridge * Eigen::Matrix<double, kParams, kParams>::Identity();
    for (size_t i = 0; i < x.size(); ++i) {
      const double p = 1.0 / (1.0 + std::exp(-x[i].dot(beta)));
      const double w = pairs[i].same ? wpos : wneg;
      g += w * (p - (pairs[i].same ? 1.0 : 0.0)) * x[i];
      h += w * p * (1 - p) * x[i] * x[i].transpose();
    }
    const Vec step = h.ldlt().solve(g);
    if (!step.allFinite()) break;
    double t = 1;
    Vec next = beta - step;
    double next_loss = loss(next);
    while (!(next_loss <= current) && t > 1e-6) {
      t *= 0.5;
      next = beta - t * step;
      next_loss = loss(next);
    }
    if (!(next_loss <= current)) break;
    const double change = current - next_loss;
    beta = next;
    current = next_loss;
    if (change < 1e-12) break;
  }
  *intercept = beta(0);
  std::array<double, tracker::kFusionFeatures> k{}, v{};
  for (int j = 0; j < tracker::kFusionFeatures; ++j) {
    k[size_t(j)] = beta(1 + j);
    v[size_t(j)] = beta(1 + tracker::kFusionFeatures + j);
  }
  return tracker::AdaptiveFusionWeights(k, v);
}

FusionFigures FusionFiguresOf(const std::vector<FusionPair>& pairs,
                              const tracker::AdaptiveFusionWeights& weights) {
  FusionFigures f;
  std::vector<std::pair<double, int>> fixed, adaptive;
  const double height_edges[] = {0, 16, 32, 64};
  const double miss_edges[] = {0, 1, 3, 6};
  double h_sum[4] = {}, h_n[4] = {}, m_sum[4] = {}, m_n[4] = {};
  for (const FusionPair& p : pairs) {
    (p.same ? f.same : f.other) += 1;
    double wk = 0.5, wv = 0.5;
    weights.Weights(p.conditions, &wk, &wv);
    fixed.push_back({0.5 * p.llr_kinematic + 0.5 * p.llr_visual, p.same ? 1 : 0});
    adaptive.push_back({wk * p.llr_kinematic + wv * p.llr_visual, p.same ? 1 : 0});
    int hb = 0, mb = 0;
    for (int b = 0; b < 4; ++b) {
      if (p.conditions.box_height_px >= height_edges[b]) hb = b;
      if (p.conditions.frames_since_update >= miss_edges[b]) mb = b;
    }
    const double share = wk + wv > 0 ? wv / (wk + wv) : 0.5;
    h_sum[hb] += share, h_n[hb] += 1;
    m_sum[mb] += share, m_n[mb] += 1;
  }
  f.auc_fixed = PairAuc(fixed);
  f.auc_adaptive = PairAuc(adaptive);
  for (int b = 0; b < 4; ++b) {
    if (h_n[b] > 0) f.visual_weight_by_height_px.push_back({height_edges[b], h_sum[b] / h_n[b]});
    if (m_n[b] > 0) f.visual_weight_by_misses.push_back({miss_edges[b], m_sum[b] / m_n[b]});
  }
  return f;
}

FuserCalibrationResult CalibrateFuser(const FuserCalibrationOptions& o) {
  tracker::TrackerSetup setup;
  setup.models_dir = o.models_dir;
  const tracker::ResolvedTracker r = tracker::ResolveTracker(o.configuration, setup);
  if (r.spec->visual.empty())
    throw InputError({"--configuration", 0, 0}, "--configuration", o.configuration,
                     "has no visual part: nothing to fuse");
  const TrackletDataset dataset(o.data_dir);
  std::vector<FusionPair> fit, held_out;
  FuserCalibrationResult result;
  uint64_t stream = 0;
  for (Split split : {Split::kTrain, Split::kValidation, Split::kTest}) {
    for (const TrackletSequence& seq : dataset.Load(split)) {
      ++stream;
      if (o.progress) std::cerr << "calibrate-fuser: " << seq.name() << " (" << ToString(split) << ")\n";
      const bool test = split == Split::kTest;
      CollectPairs(seq, r, o, stream, test ? &held_out : &fit);
      (test ? result.sequences_held_out : result.sequences_fit) += 1;
    }
  }
  bool have_same = false, have_other = false;
  for (const FusionPair& p : fit) (p.same ? have_same : have_other) = true;
  if (!have_same || !have_other)
    throw InputError(o.data_dir, "the train and validation sequences gave no pair of each kind in the "
                                 "kinematic gate: nothing to fit");
  result.weights = FitFusionWeights(fit, &result.intercept);
  result.fit = FusionFiguresOf(fit, result.weights);
  result.held_out = FusionFiguresOf(held_out, result.weights);
  return result;
}

namespace {
nlohmann::json FiguresJson(const FusionFigures& f) {
  nlohmann::json j = {{"pairs_same", f.same}, {"pairs_other", f.other},
                      {"auc_fixed_50_50", f.auc_fixed}, {"auc_adaptive", f.auc_adaptive}};
  for (const auto& [edge, w] : f.visual_weight_by_height_px)
    j["visual_weight_by_box_height_px_from"][std::to_string(int(edge))] = w;
  for (const auto& [edge, w] : f.visual_weight_by_misses)
    j["visual_weight_by_frames_since_update_from"][std::to_string(int(edge))] = w;
  return j;
}
}  // namespace

nlohmann::json FuserCalibrationJson(const FuserCalibrationOptions& o, const FuserCalibrationResult& r,
                                    const nlohmann::json& card) {
  nlohmann::json j;
  j["format"] = "skytrack-fuser-weights";
  j["weights"] = tracker::AdaptiveFusionWeightsJson(r.weights);
  j["intercept"] = r.intercept;
  nlohmann::json c = card;
  c["configuration"] = o.configuration;
  c["options"] = {{"seed", o.seed}, {"drop_probability", o.drop_probability},
                  {"max_misses", o.max_misses}, {"max_others", o.max_others}};
  c["sequences_fit"] = r.sequences_fit;
  c["sequences_held_out"] = r.sequences_held_out;
  c["fit_figures"] = FiguresJson(r.fit);
  c["held_out_figures"] = FiguresJson(r.held_out);
  j["card"] = c;
  return j;
}

}  // namespace skytrack::learn
