#include "learn/deepekf_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/mot_io.h"
#include "learn/deepekf_data.h"
#include "learn/tracklets.h"
#include "tracker/geo_ekf.h"
#include "tracker/learned/deepekf_model.h"
#include "tracker/learned/embedder.h"
#include "tracker/pixel_ekf.h"

namespace skytrack::learn {
namespace {

using tracker::FrameContext;
using tracker::Observation;
using tracker::SignatureComparator;
using tracker::SignatureState;

const char* const kModels[] = {"deepekf", "pixel-ekf", "geo-ekf"};
const char* const kConditions[] = {"steady", "zoom_change", "platform_turn", "gimbal_slew", "gap",
                                    "vehicle"};

struct Outcome {  // one model on one sample
  bool right = false;
  double true_ll = 0;
  double centre_error = std::numeric_limits<double>::quiet_NaN();
};

struct Accumulator {
  long n = 0, right = 0;
  double ll = 0;
  double err[3] = {0, 0, 0};
  long err_n[3] = {0, 0, 0};
  void Add(const Outcome& o, int horizon) {
    ++n;
    right += o.right ? 1 : 0;
    ll += o.true_ll;
    const int hs[3] = {1, 5, 10};
    for (int i = 0; i < 3; ++i)
      if (horizon == hs[i] && std::isfinite(o.centre_error)) {
        err[i] += o.centre_error;
        ++err_n[i];
      }
  }
  ModelFigures Figures() const {
    ModelFigures f;
    f.samples = n;
    f.association_accuracy = n ? double(right) / double(n) : 0;
    f.mean_log_likelihood = n ? ll / double(n) : 0;
    f.centre_error_h1 = err_n[0] ? err[0] / double(err_n[0]) : 0;
    f.centre_error_h5 = err_n[1] ? err[1] / double(err_n[1]) : 0;
    f.centre_error_h10 = err_n[2] ? err[2] / double(err_n[2]) : 0;
    f.samples_h1 = err_n[0];
    f.samples_h5 = err_n[1];
    f.samples_h10 = err_n[2];
    return f;
  }
};

double CentreError(const BoundingBox& predicted, const BoundingBox& truth) {
  const double dx = predicted.x_px + 0.5 * predicted.w_px - (truth.x_px + 0.5 * truth.w_px);
  const double dy = predicted.y_px + 0.5 * predicted.h_px - (truth.y_px + 0.5 * truth.h_px);
  return std::hypot(dx, dy) / std::max(1.0, truth.h_px);
}

FrameContext ContextOf(const TrackletSequence& seq, int frame) {
  FrameContext c;
  c.frame = frame;
  c.t_s = (frame - 1) / seq.info().frame_rate_hz;
  c.dt_s = 1.0 / seq.info().frame_rate_hz;
  c.image_width_px = seq.info().image_width_px;
  c.image_height_px = seq.info().image_height_px;
  c.metadata = size_t(frame) <= seq.metadata().size() ? &seq.metadata()[size_t(frame - 1)] : nullptr;
  return c;
}

// An EKF run over the sample: the history's frames, then misses to the target frame. The
// history's detections keep their class, as the tracker gives them (the geo EKF's initial speed
// prior is by class: tracker/geo_ekf.h); the candidates are scored by their boxes.
Outcome RunEkf(const SignatureComparator& ekf, const TrackletSequence& seq, const DeepEkfSample& s,
               const std::vector<int>& history_frames, const std::vector<Detection>& history,
               int target_frame) {
  Outcome o;
  auto obs_of = [](const BoundingBox& b) {
    Observation ob;
    ob.detection.box = b;
    return ob;
  };
  auto obs_of_detection = [](const Detection& d) {
    Observation ob;
    ob.detection = d;
    return ob;
  };
  std::unique_ptr<SignatureState> state =
      ekf.Initiate(obs_of_detection(history[0]), ContextOf(seq, history_frames[0]));
  size_t next = 1;
  for (int f = history_frames[0] + 1; f <= target_frame; ++f) {
    const FrameContext ctx = ContextOf(seq, f);
    ekf.Predict(*state, ctx);
    if (f == target_frame) break;
    if (next < history_frames.size() && history_frames[next] == f) {
      state = ekf.Update(*state, obs_of_detection(history[next]), ctx);
      ++next;
    } else {
      ekf.Miss(*state, ctx);
    }
  }
  const FrameContext ctx = ContextOf(seq, target_frame);
  double best = -std::numeric_limits<double>::infinity();
  int best_k = -1;
  for (size_t k = 0; k < s.candidate_boxes.size(); ++k) {
    const tracker::Score sc = ekf.Compare(*state, obs_of(s.candidate_boxes[k]), ctx);
    const double ll = sc.in_gate && std::isfinite(sc.log_likelihood)
                          ? sc.log_likelihood
                          : -std::numeric_limits<double>::infinity();
    if (int(k) == s.true_candidate) o.true_ll = std::isfinite(sc.log_likelihood) ? sc.log_likelihood : -1e3;
    if (ll > best) {
      best = ll;
      best_k = int(k);
    }
  }
  o.right = best_k == s.true_candidate;
  BoundingBox box;
  if (ekf.PredictedBox(*state, &box)) o.centre_error = CentreError(box, s.truth);
  return o;
}

bool Overlaps(const EventRecord& e, int a, int b) { return e.first_frame <= b && e.last_frame >= a; }

}  // namespace

TrackletDatasetOptions DeepEkfCheckDatasetOptions(const std::string& out_dir,
                                                  const std::string& assets_dir) {
  TrackletDatasetOptions o;
  o.out_dir = out_dir;
  o.assets_dir = assets_dir;
  o.sequences = 6;
  o.seed = 4242;
  o.frames = 60;
  o.width_px = 320;
  o.height_px = 240;
  o.validation_fraction = 0.2;
  o.test_fraction = 0.5;
  return o;
}

DeepEkfEvalOptions DeepEkfCheckEvalOptions(const std::string& model, const std::string& reid_model,
                                           const std::string& data_dir) {
  DeepEkfEvalOptions o;
  o.model = model;
  o.reid_model = reid_model;
  o.data_dir = data_dir;
  o.samples = 400;
  o.seed = 4242;
  return o;
}

DeepEkfEvalResult EvaluateDeepEkf(const DeepEkfEvalOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.samples < 1) throw InputError("--samples", "must be >= 1");
  if (o.max_candidates < 2) throw InputError("--max-candidates", "must be >= 2");
  Split split;
  if (o.split == "test") split = Split::kTest;
  else if (o.split == "validation") split = Split::kValidation;
  else throw InputError("--split", "\"" + o.split + "\": must be test or validation");
  const auto model = tracker::learned::DeepEkfModel::Load(o.model, o.threads);
  const auto embedder = tracker::learned::ChipEmbedder::Load(o.reid_model, o.threads);
  if (embedder->dim() != model->config().embedding_dim)
    throw InputError(o.reid_model, "its embedding length differs from what " + o.model + " reads");
  const TrackletDataset data(o.data_dir);
  const std::vector<TrackletSequence> seqs = data.Load(split);
  if (seqs.empty()) throw InputError(o.data_dir, "no " + o.split + " sequences");
  const std::vector<PreparedSequence> prepared = PrepareSequences(seqs, *embedder);
  std::vector<std::vector<EventRecord>> events(seqs.size());
  for (size_t i = 0; i < seqs.size(); ++i) {
    const std::string path = seqs[i].dir() + "/events.csv";
    if (std::filesystem::exists(path)) events[i] = ReadEvents(path);
  }
  SamplerOptions so;
  so.min_input = 1;
  so.max_input = model->config().max_steps;
  so.min_horizon = 1;
  so.max_horizon = std::min(15, model->config().max_horizon);
  so.min_detections_in_input = 1;
  const std::vector<TrackletSample> draws = DrawSamples(seqs, so, o.samples, o.seed);

  // EKFs per sequence (the geo EKF anchored at the first row's frame centre, as the tracker does).
  const tracker::PixelEkfComparator pixel;
  std::vector<std::unique_ptr<tracker::GeoEkfComparator>> geo;
  for (const TrackletSequence& s : seqs) {
    std::optional<geometry::Geodetic> anchor;
    if (!s.metadata().empty()) {
      const FrameMetadata& md = s.metadata()[0];
      if (std::isfinite(md.frame_center_latitude_deg) && std::isfinite(md.frame_center_longitude_deg) &&
          std::isfinite(md.frame_center_elevation_m))
        anchor = geometry::Geodetic{md.frame_center_latitude_deg, md.frame_center_longitude_deg,
                                    md.frame_center_elevation_m};
    }
    geo.push_back(std::make_unique<tracker::GeoEkfComparator>(tracker::GeoEkfOptions{}, anchor));
  }

  std::map<std::string, Accumulator> overall;
  std::map<std::string, std::map<std::string, Accumulator>> by_condition;
  DeepEkfEvalResult result;
  tracker::learned::FeatureTrouble trouble;
  const int max_steps = model->config().max_steps;
  constexpr size_t kChunk = 128;
  for (size_t c0 = 0; c0 < draws.size(); c0 += kChunk) {
    const size_t c1 = std::min(draws.size(), c0 + kChunk);
    std::vector<DeepEkfSample> samples;
    for (size_t i = c0; i < c1; ++i)
      samples.push_back(BuildSample(prepared, draws[i], max_steps, o.max_candidates, &trouble));
    // DeepEKF in three batches.
    std::vector<tracker::learned::TrackletInput> tin(samples.size());
    for (size_t i = 0; i < samples.size(); ++i) {
      tin[i].steps = samples[i].steps;
      tin[i].embeddings = samples[i].embeddings;
    }
    const auto enc = model->Encode(tin);
    std::vector<cv::Mat> anchor_ctx;
    for (const auto& s : samples) anchor_ctx.push_back(s.anchor_context);
    const auto actx = model->ContextFeatures(anchor_ctx);
    std::vector<tracker::learned::ProjectionInput> pin(samples.size());
    for (size_t i = 0; i < samples.size(); ++i) {
      pin[i].encoding = enc[i].get();
      pin[i].anchor_context = actx[i].get();
      pin[i].horizon = samples[i].horizon;
    }
    const auto proj = model->Project(pin);
    std::vector<cv::Mat> cctx;
    std::vector<size_t> owner;
    for (size_t i = 0; i < samples.size(); ++i)
      for (const cv::Mat& m : samples[i].candidate_contexts) {
        cctx.push_back(m);
        owner.push_back(i);
      }
    const auto cfeat = model->ContextFeatures(cctx);
    std::vector<tracker::learned::CandidateInput> cin;
    size_t p = 0;
    for (size_t i = 0; i < samples.size(); ++i)
      for (size_t k = 0; k < samples[i].candidate_steps.size(); ++k, ++p) {
        tracker::learned::CandidateInput c;
        c.encoding = enc[i].get();
        c.step = samples[i].candidate_steps[k];
        c.embedding = samples[i].candidate_embeddings[k].get();
        c.context = cfeat[p].get();
        c.decoder = samples[i].candidate_decoder;
        cin.push_back(c);
      }
    const auto cl = model->EncodeCandidates(cin);
    result.candidates += long(cin.size());
    p = 0;
    for (size_t i = 0; i < samples.size(); ++i) {
      const DeepEkfSample& s = samples[i];
      const TrackletSample& d = draws[c0 + i];
      const TrackletSequence& seq = seqs[size_t(d.sequence)];
      std::map<std::string, Outcome> out;
      {
        Outcome od;
        double best = -std::numeric_limits<double>::infinity();
        int best_k = -1;
        for (size_t k = 0; k < s.candidate_steps.size(); ++k, ++p) {
          const double ll = tracker::learned::DeepEkfLogLikelihood(
              cl[p], proj[i], tracker::learned::BoxTarget(*s.anchor, s.candidate_boxes[k]));
          if (int(k) == s.true_candidate) od.true_ll = ll;
          if (ll > best) {
            best = ll;
            best_k = int(k);
          }
        }
        od.right = best_k == s.true_candidate;
        // The box as the comparator writes it: the head's mean plus the prior's excess over the
        // feature clamp (PriorBox::excess).
        std::array<float, 4> mean = proj[i].box_mean;
        for (size_t k = 0; k < 4; ++k) mean[k] += s.prior_excess[k];
        od.centre_error = CentreError(tracker::learned::BoxFromTarget(*s.anchor, mean), s.truth);
        out["deepekf"] = od;
      }
      // The same history for the EKFs.
      std::vector<int> frames;
      std::vector<Detection> history;
      for (const TrackletStep& row : seq.steps(d.entity))
        if (row.frame >= d.first_input_frame && row.frame <= d.last_input_frame && row.det_index >= 0) {
          frames.push_back(row.frame);
          history.push_back(seq.detections()[size_t(row.frame - 1)][size_t(row.det_index)].detection);
        }
      if (int(frames.size()) > max_steps) {
        frames.erase(frames.begin(), frames.end() - max_steps);
        history.erase(history.begin(), history.end() - max_steps);
      }
      out["pixel-ekf"] = RunEkf(pixel, seq, s, frames, history, d.target_frame);
      out["geo-ekf"] = RunEkf(*geo[size_t(d.sequence)], seq, s, frames, history, d.target_frame);
      // Conditions.
      std::set<std::string> cond;
      for (const EventRecord& e : events[size_t(d.sequence)]) {
        if (!Overlaps(e, d.last_input_frame, d.target_frame)) continue;
        if (e.kind == EventKind::kZoom) cond.insert("zoom_change");
        if (e.kind == EventKind::kPlatformTurn) cond.insert("platform_turn");
        if (e.kind == EventKind::kGimbalSlew) cond.insert("gimbal_slew");
      }
      if (d.horizon_frames() >= 5) cond.insert("gap");
      if (cond.empty()) cond.insert("steady");
      // Beside the events: the anchor is a vehicle (cars and trucks, fast on the roads).
      if (tracker::IsVehicleClass(s.anchor->class_id)) cond.insert("vehicle");
      for (const auto& [name, outcome] : out) {
        overall[name].Add(outcome, d.horizon_frames());
        for (const std::string& c : cond) by_condition[c][name].Add(outcome, d.horizon_frames());
      }
    }
  }
  for (const char* m : kModels) result.overall[m] = overall[m].Figures();
  for (const char* c : kConditions)
    for (const char* m : kModels) result.conditions[c][m] = by_condition[c][m].Figures();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

namespace {
nlohmann::json FiguresJson(const ModelFigures& f) {
  return {{"samples", f.samples},
          {"association_accuracy", f.association_accuracy},
          {"mean_log_likelihood", f.mean_log_likelihood},
          {"centre_error_h1", f.centre_error_h1},
          {"centre_error_h5", f.centre_error_h5},
          {"centre_error_h10", f.centre_error_h10},
          {"samples_h1", f.samples_h1},
          {"samples_h5", f.samples_h5},
          {"samples_h10", f.samples_h10}};
}
}  // namespace

nlohmann::json ToJson(const DeepEkfEvalResult& r) {
  nlohmann::json j;
  for (const auto& [m, f] : r.overall) j["overall"][m] = FiguresJson(f);
  for (const auto& [c, models] : r.conditions)
    for (const auto& [m, f] : models) j["conditions"][c][m] = FiguresJson(f);
  return j;
}

std::string FormatTable(const DeepEkfEvalResult& r) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%-14s %-10s %8s %9s %10s %8s %8s %8s\n", "condition", "model",
                "samples", "assoc_acc", "mean_ll", "err_h1", "err_h5", "err_h10");
  out << line;
  auto row = [&](const std::string& c, const std::string& m, const ModelFigures& f) {
    std::snprintf(line, sizeof line, "%-14s %-10s %8ld %9.3f %10.2f %8.3f %8.3f %8.3f\n", c.c_str(),
                  m.c_str(), f.samples, f.association_accuracy, f.mean_log_likelihood,
                  f.centre_error_h1, f.centre_error_h5, f.centre_error_h10);
    out << line;
  };
  for (const char* m : kModels)
    if (r.overall.count(m)) row("overall", m, r.overall.at(m));
  for (const char* c : kConditions)
    if (r.conditions.count(c))
      for (const char* m : kModels)
        if (r.conditions.at(c).count(m)) row(c, m, r.conditions.at(c).at(m));
  return out.str();
}

}  // namespace skytrack::learn
