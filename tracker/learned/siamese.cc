#include "tracker/learned/siamese.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "tracker/configurations.h"
#include "tracker/parts.h"

namespace skytrack::tracker::learned {
namespace {

// Option structs whose default model differs (the table reads defaults from T{}).
struct PlainOptions : SiameseOptions {
  PlainOptions() { model = "reid-plain.pt"; }
};
struct AttentionOptions : SiameseOptions {
  AttentionOptions() { model = "reid-attn.pt"; }
};

template <class T>
const OptionTable<T>& SiameseTable() {
  static const auto t = OptionTable<T>()
      .File("model", &T::model, "the network (MODEL.pt; its card MODEL.json beside it holds the "
                                "distance calibration)")
      .Int("gallery_size", &T::gallery_size, OptionRange::Closed(1, 100),
           "most recent embeddings kept per hypothesis")
      .Real("max_abs_llr", &T::max_abs_llr, OptionRange::Above(0),
            "clamp of the calibrated log-likelihood ratio")
      .Int("background_patches", &T::background_patches, OptionRange::Closed(0, 100),
           "local background chips embedded per frame, of the lowest-scored detections; a score "
           "counts only what it matches better than they do (0: off)")
      .Int("threads", &T::threads, OptionRange::Closed(1, 64), "libtorch threads for the embedding");
  return t;
}

// A comparator refuses options that break a rule of the part's table (the same text --set gives).
void CheckOptions(const SiameseOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("SiameseOptions: " + error);
}

template <class T>
PartDefinition SiamesePart(const std::string& name, const std::string& description) {
  PartDefinition p{name, PartRole::kVisual, description, SiameseTable<T>().specs(), nullptr, nullptr,
                   [](const OptionValues& v, std::string* e) { return SiameseTable<T>().Read(v).IsValid(e); }};
  p.make_comparator = [name](const OptionValues& v, const PartContext&) {
    const T o = SiameseTable<T>().Read(v);
    return std::make_unique<SiameseComparator>(name, o);
  };
  return p;
}

}  // namespace

const OptionTable<SiameseOptions>& SiameseOptionTable() { return SiameseTable<SiameseOptions>(); }

bool SiameseOptions::IsValid(std::string* error) const { return SiameseOptionTable().Check(*this, error); }

std::string CardPathOf(const std::string& model_path) {
  return std::filesystem::path(model_path).replace_extension(".json").string();
}

std::pair<double, double> ReadCardLlr(const std::string& card_path, const std::string& written_by,
                                      const std::string& form) {
  const nlohmann::json llr = ReadCardLlrObject(card_path, written_by, form);
  return {llr["a"].get<double>(), llr["b"].get<double>()};
}

nlohmann::json ReadCardLlrObject(const std::string& card_path, const std::string& written_by,
                                 const std::string& form) {
  CheckInputFileType(card_path);  // a FIFO in the card's place must not block
  std::ifstream in(card_path);
  if (!in)
    throw InputError(card_path, "model card not found (MODEL.json beside MODEL.pt, written by " +
                                    written_by + ")");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    std::string what = e.what();
    throw InputError(card_path, "not a JSON model card: " + what.substr(0, what.find('\n')));
  }
  const nlohmann::json* llr = nullptr;
  if (j.is_object() && j.contains("calibration") && j["calibration"].is_object() &&
      j["calibration"].contains("llr"))
    llr = &j["calibration"]["llr"];
  if (!llr || !llr->is_object() || !llr->contains("a") || !llr->contains("b") ||
      !(*llr)["a"].is_number() || !(*llr)["b"].is_number())
    throw InputError(card_path, "calibration.llr: must hold numbers a and b (llr = a + b * " + form + ")");
  return *llr;
}

LlrMap ReadLlrMap(const std::string& card_path) {
  const auto [a, b] = ReadCardLlr(card_path, "skytrack train reid", "distance");
  LlrMap m{a, b};
  if (!std::isfinite(m.a) || !std::isfinite(m.b) || !(m.b < 0))
    throw InputError(card_path, "calibration.llr: a must be finite and b finite and < 0 (a larger "
                                "distance must be less likely the same identity)");
  return m;
}

SiameseComparator::SiameseComparator(std::string name, SiameseOptions options)
    : name_(std::move(name)), options_(std::move(options)) {
  CheckOptions(options_);
  if (options_.model.empty()) throw InputError(name_ + ".model", "a model file is required");
  llr_ = ReadLlrMap(CardPathOf(options_.model));
  embedder_ = ChipEmbedder::Shared(options_.model, options_.threads);
}

SiameseComparator::SiameseComparator(std::string name, SiameseOptions options,
                                     std::shared_ptr<const ChipEmbedder> embedder, LlrMap llr)
    : name_(std::move(name)), options_(std::move(options)), embedder_(std::move(embedder)), llr_(llr) {
  CheckOptions(options_);
  if (!embedder_) throw std::invalid_argument("SiameseComparator: no embedder");
}

double SiameseComparator::Llr(double distance) const {
  const double v = llr_.a + llr_.b * distance;
  if (!std::isfinite(v)) return 0;
  return std::clamp(v, -options_.max_abs_llr, options_.max_abs_llr);
}

void SiameseComparator::BeginFrame(const FrameInput& frame) {
  frame_begun_ = true;
  frame_number_ = frame.context.frame;
  frame_chips_.assign(frame.observations.size(), nullptr);
  frame_embeddings_.assign(frame.observations.size(), nullptr);
  frame_background_.clear();
  std::vector<cv::Mat> chips;
  std::vector<cv::Scalar> means;
  std::vector<size_t> at;
  for (size_t i = 0; i < frame.observations.size(); ++i) {
    const cv::Mat& c = frame.observations[i].chip_pixels;
    if (c.empty()) continue;
    frame_chips_[i] = c.data;
    chips.push_back(c);
    means.push_back(frame.observations[i].frame_mean_bgr);
    at.push_back(i);
  }
  if (chips.empty()) return;
  // The background cohort: the local background of the lowest-scored detections.
  std::vector<size_t> with_background;
  for (size_t i : at)
    if (!frame.observations[i].background_pixels.empty()) with_background.push_back(i);
  std::stable_sort(with_background.begin(), with_background.end(), [&](size_t a, size_t b) {
    return frame.observations[a].detection.score < frame.observations[b].detection.score;
  });
  const size_t n_background =
      std::min(with_background.size(), static_cast<size_t>(options_.background_patches));
  // The detections and then the cohort's chips in one batch: a forward pass of its own for the
  // 3 background chips cost as much again as 2-3 chips in the frame's batch (bench_crowd, the
  // attention rows, docs/experiments.md "The re-identification networks' inference, again").
  // Another comparator of the same model file and options that embeds the frame's chips gets
  // this batch's rows back (ChipEmbedder::Shared).
  for (size_t k = 0; k < n_background; ++k) {
    chips.push_back(frame.observations[with_background[k]].background_pixels);
    means.push_back(frame.observations[with_background[k]].frame_mean_bgr);
  }
  const Embeddings e = embedder_->Embed(chips, means);
  embedded_ += static_cast<long>(at.size());
  for (size_t k = 0; k < at.size(); ++k)
    frame_embeddings_[at[k]] = std::make_shared<const std::vector<float>>(
        e.row(static_cast<int>(k)), e.row(static_cast<int>(k)) + e.dim);
  background_embedded_ += static_cast<long>(n_background);
  for (size_t k = at.size(); k < chips.size(); ++k)
    frame_background_.emplace_back(e.row(static_cast<int>(k)), e.row(static_cast<int>(k)) + e.dim);
}

std::shared_ptr<const std::vector<float>> SiameseComparator::EmbeddingOf(
    const Observation& obs, const FrameContext& frame) const {
  if (obs.chip_pixels.empty()) return nullptr;
  if (frame_begun_ && frame.frame == frame_number_ && obs.index >= 0 &&
      obs.index < static_cast<int>(frame_chips_.size()) &&
      frame_chips_[size_t(obs.index)] == obs.chip_pixels.data && frame_embeddings_[size_t(obs.index)])
    return frame_embeddings_[size_t(obs.index)];
  const Embeddings e = embedder_->Embed({obs.chip_pixels}, {obs.frame_mean_bgr});
  ++embedded_outside_;
  return std::make_shared<const std::vector<float>>(e.row(0), e.row(0) + e.dim);
}

void SiameseComparator::Describe(const FrameInput& frame,
                                 std::vector<AppearanceFeature>* features) const {
  features->assign(frame.observations.size(), {});
  for (size_t i = 0; i < frame.observations.size(); ++i) {
    const auto e = EmbeddingOf(frame.observations[i], frame.context);
    if (!e) continue;
    (*features)[i].kind = AppearanceFeature::Kind::kEmbedding;
    (*features)[i].values = *e;
  }
}

bool SiameseComparator::Distance(const std::vector<AppearanceFeature>& a,
                                 const std::vector<AppearanceFeature>& b, double* distance) const {
  return SmallestPairDistance(a, b, [](const float* x, const float* y, size_t n) {
    return EuclideanDistance(x, y, static_cast<int>(n));
  }, distance);
}

std::unique_ptr<SignatureState> SiameseComparator::Initiate(const Observation& obs,
                                                            const FrameContext& frame) const {
  auto s = std::make_unique<SiameseState>();
  if (auto e = EmbeddingOf(obs, frame)) s->gallery.push_back(std::move(e));
  return s;
}

double SiameseComparator::GalleryLlr(const SiameseState& s, const float* x, int dim) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& g : s.gallery) best = std::min(best, double(EuclideanDistance(g->data(), x, dim)));
  return Llr(best);
}

double SiameseComparator::GroundLlr(const SiameseState& s) const {
  double ground = 0;  // floored at 0: ground that matches worse than chance changes nothing
  if (s.gallery.empty()) return ground;
  const int dim = static_cast<int>(s.gallery.front()->size());
  for (const auto& b : frame_background_)
    if (static_cast<int>(b.size()) == dim) ground = std::max(ground, GalleryLlr(s, b.data(), dim));
  return ground;
}

// The hypothesis's ground term, once per frame (not once per detection it is compared with).
void SiameseComparator::Predict(SignatureState& state, const FrameContext& frame) const {
  auto& s = static_cast<SiameseState&>(state);
  if (!frame_begun_ || frame.frame != frame_number_) return;
  s.ground_llr = GroundLlr(s);
  s.ground_frame = frame.frame;
}

Score SiameseComparator::Compare(const SignatureState& state, const Observation& obs,
                                 const FrameContext& frame) const {
  const auto& s = static_cast<const SiameseState&>(state);
  Score score;  // neutral: llr 0
  const auto e = s.gallery.empty() ? nullptr : EmbeddingOf(obs, frame);
  if (!e) {
    ++no_chip_;
    return score;
  }
  ++compared_;
  double llr = GalleryLlr(s, e->data(), static_cast<int>(e->size()));
  if (frame_begun_ && frame.frame == frame_number_ && !frame_background_.empty()) {
    const double ground = s.ground_frame == frame.frame ? s.ground_llr : GroundLlr(s);
    if (ground > 0) {
      llr -= ground;
      ++background_lowered_;
    }
  }
  score.log_likelihood = llr;
  return score;
}

std::unique_ptr<SignatureState> SiameseComparator::Update(const SignatureState& predicted,
                                                          const Observation& obs,
                                                          const FrameContext& frame) const {
  auto s = std::make_unique<SiameseState>(static_cast<const SiameseState&>(predicted));
  s->ground_frame = 0;  // the gallery changes: the ground term is worked out again
  if (auto e = EmbeddingOf(obs, frame)) {
    s->gallery.push_back(std::move(e));
    while (static_cast<int>(s->gallery.size()) > options_.gallery_size) s->gallery.pop_front();
  }
  return s;
}

std::map<std::string, double> SiameseComparator::Counters() const {
  return {{"siamese_embedded", static_cast<double>(embedded_ + embedded_outside_)},
          {"siamese_embedded_outside_frame", static_cast<double>(embedded_outside_)},
          {"siamese_compared", static_cast<double>(compared_)},
          {"siamese_no_chip", static_cast<double>(no_chip_)},
          {"siamese_background_embedded", static_cast<double>(background_embedded_)},
          {"siamese_background_lowered", static_cast<double>(background_lowered_)}};
}

void RegisterSiameseParts() {
  static std::once_flag once;
  std::call_once(once, [] {
    RegisterPart(SiamesePart<PlainOptions>(
        "siamese", "Siamese CNN re-identification (plain network), calibrated llr of the embedding "
                   "distance to the hypothesis's recent embeddings"));
    RegisterPart(SiamesePart<AttentionOptions>(
        "siamese-attn", "Siamese re-identification with multi-head attention pooling, calibrated "
                        "llr of the embedding distance to the hypothesis's recent embeddings"));
    RegisterConfiguration({"mht-ekf-siamese",
                           "track-oriented MHT, 50/50 fusion of pixel EKF and Siamese CNN "
                           "re-identification (models/reid-plain.pt)",
                           "mht", "pixel-ekf", "siamese", {}});
    RegisterConfiguration({"mht-ekf-siamese-attn",
                           "track-oriented MHT, 50/50 fusion of pixel EKF and Siamese "
                           "re-identification with attention heads (models/reid-attn.pt)",
                           "mht", "pixel-ekf", "siamese-attn", {}});
    RegisterConfiguration({"mht-ekf-siamese-attn-adaptive",
                           "as mht-ekf-siamese-attn, the two scores weighed per pair by the "
                           "adaptive fuser fitted for it (models/fuser-mht-ekf-siamese-attn.json)",
                           "mht", "pixel-ekf", "siamese-attn",
                           {{"adaptive-fuser.weights", "fuser-mht-ekf-siamese-attn.json"}},
                           "adaptive-fuser"});
  });
}

}  // namespace skytrack::tracker::learned
