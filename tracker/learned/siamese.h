#pragma once
// Siamese re-identification comparators `siamese` (plain network) and `siamese-attn` (attention
// network): the paper's long-term appearance signature (section "Long-Term Tracking
// (Re-identification) with Siamese Networks"). Torch-free: inference is behind ChipEmbedder.
//
// Each hypothesis keeps a gallery of the embeddings of its last `gallery_size` detections. A
// detection's score is the calibrated log-likelihood ratio of its Euclidean distance d to the
// nearest gallery embedding:
//   llr(d) = clamp(a + b d, -max_abs_llr, +max_abs_llr)
// with (a, b) the model card's fitted map (MODEL.json next to MODEL.pt, "calibration"."llr",
// fitted by `skytrack train reid` on validation identities; learn/calibration.h):
//   log_likelihood = llr(d), log_likelihood_null = 0.
// Every detection of a frame is embedded once, in one batch, in BeginFrame (comparator.h) and
// shared by every hypothesis through Observation::index; a detection of a frame that was not
// begun is embedded alone (same numbers, counted in siamese_embedded_outside_frame).
// A detection without a chip (no images, or a box outside the image), or a hypothesis whose
// gallery is empty, is scored neutral (llr 0) and counted in siamese_no_chip. The comparator
// never gates (the kinematic part gates).
//
// The background cohort. The networks learned to tell people and vehicles apart, not to tell them
// from the ground: two chips of bare ground (false alarms) embed close together, so without a
// check a track that started on clutter gains the full +max_abs_llr from every further false
// alarm and outlives the real targets (three_walkers_field with 4 false alarms per frame: MOTA
// -2.09 against +0.35 with SSD). So the comparator also embeds, in a second batch per frame, the
// local background (Observation::background_pixels) of up to `background_patches` detections,
// those of the lowest detector score first (the likeliest false alarms; ties by index). A
// hypothesis's score then only counts what the detection matches better than the frame's ground:
//   llr = llr(d) - max(0, max_k llr(d_k)),   d_k = distance of background chip k to the gallery.
// A track of a person or a vehicle lies far from the ground (llr(d_k) < 0): its scores are
// unchanged. A track of ground patches gets ~0 from further ground patches. Pairs whose score was
// lowered are counted in siamese_background_lowered.
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "tracker/comparator.h"
#include "tracker/learned/embedder.h"
#include "tracker/options.h"
#include "tracker/reacquire_appearance.h"

namespace skytrack::tracker::learned {

struct SiameseOptions {
  std::string model;         // MODEL.pt (its card MODEL.json beside it), required
  int gallery_size = 5;      // most recent embeddings kept per hypothesis, [1, 100]
  double max_abs_llr = 10;   // clamp of the calibrated llr, > 0
  int background_patches = 3;  // background chips embedded per frame (cohort), [0, 100]; 0: none
  int threads = 1;           // libtorch threads for the embedding, [1, 64]

  // Whether every option keeps its rule in SiameseOptionTable(); otherwise false and *error
  // (when not null) is "KEY: VALUE: RULE", the text --set gives. The comparator calls it.
  bool IsValid(std::string* error) const;
};

// The options of the "siamese" and "siamese-attn" parts (their registered tables differ only in
// the default model): what --set, a tracker file and IsValid check.
const OptionTable<SiameseOptions>& SiameseOptionTable();

// The distance calibration read from a model card.
struct LlrMap {
  double a = 0, b = 0;
};
// Reads "calibration"."llr" {"a", "b"} of the card CARD_PATH; throws InputError naming the file
// (missing, not JSON, or without a finite a and a negative b).
LlrMap ReadLlrMap(const std::string& card_path);
// The numbers (a, b) of a model card's "calibration"."llr" (llr = a + b * FORM); InputError naming
// the file when it is missing (written by WRITTEN_BY), not JSON, or without numbers a and b.
std::pair<double, double> ReadCardLlr(const std::string& card_path, const std::string& written_by,
                                      const std::string& form);
// The same card's whole "calibration"."llr" object (after the same checks), for maps with more
// terms than a and b.
nlohmann::json ReadCardLlrObject(const std::string& card_path, const std::string& written_by,
                                 const std::string& form);
// MODEL.pt -> MODEL.json.
std::string CardPathOf(const std::string& model_path);

class SiameseState final : public SignatureState {
 public:
  std::unique_ptr<SignatureState> Clone() const override {
    return std::make_unique<SiameseState>(*this);
  }
  // Most recent last; shared (immutable) between the branches of a hypothesis.
  std::deque<std::shared_ptr<const std::vector<float>>> gallery;
  // max(0, max_k llr(d_k)) of the frame's background chips against the gallery, worked out once
  // per hypothesis and frame by Predict (valid while ground_frame is the frame being scored).
  double ground_llr = 0;
  int ground_frame = 0;
};

// Re-acquisition's appearance (reacquire_appearance.h): the detection's embedding (the frame's
// batch when the frame was begun); the distance is the smallest Euclidean distance over pairs.
class SiameseComparator final : public SignatureComparator, public ReacquireAppearance {
 public:
  // `name` is the part's name ("siamese", "siamese-attn"); counters carry the "siamese_" prefix.
  // Loads the model and its card (InputError naming the file).
  SiameseComparator(std::string name, SiameseOptions options);
  // For tests: a loaded embedder and a calibration.
  SiameseComparator(std::string name, SiameseOptions options,
                    std::shared_ptr<const ChipEmbedder> embedder, LlrMap llr);

  std::string name() const override { return name_; }
  std::unique_ptr<SignatureState> Initiate(const Observation& obs,
                                           const FrameContext& frame) const override;
  void Predict(SignatureState& state, const FrameContext& frame) const override;
  Score Compare(const SignatureState& state, const Observation& obs,
                const FrameContext& frame) const override;
  std::unique_ptr<SignatureState> Update(const SignatureState& predicted, const Observation& obs,
                                         const FrameContext& frame) const override;
  // Embeds every chip of the frame in one batch.
  void BeginFrame(const FrameInput& frame) override;
  std::map<std::string, double> Counters() const override;
  const ReacquireAppearance* reacquire_appearance() const override { return this; }
  std::string appearance_name() const override { return name_; }
  void Describe(const FrameInput& frame, std::vector<AppearanceFeature>* features) const override;
  bool Distance(const std::vector<AppearanceFeature>& a, const std::vector<AppearanceFeature>& b,
                double* distance) const override;

  const SiameseOptions& options() const { return options_; }
  const LlrMap& llr_map() const { return llr_; }
  double Llr(double distance) const;

 private:
  // llr of the gallery embedding of s nearest to x (dim floats).
  double GalleryLlr(const SiameseState& s, const float* x, int dim) const;
  // max(0, max_k llr) of the begun frame's background chips against the gallery of s.
  double GroundLlr(const SiameseState& s) const;
  // The embedding of obs (from the frame's batch when obs is one of its observations), null
  // without a chip.
  std::shared_ptr<const std::vector<float>> EmbeddingOf(const Observation& obs,
                                                        const FrameContext& frame) const;

  std::string name_;
  SiameseOptions options_;
  std::shared_ptr<const ChipEmbedder> embedder_;
  LlrMap llr_;
  bool frame_begun_ = false;
  int frame_number_ = 0;
  std::vector<const unsigned char*> frame_chips_;  // identity check of an observation
  std::vector<std::shared_ptr<const std::vector<float>>> frame_embeddings_;
  std::vector<std::vector<float>> frame_background_;  // the frame's background embeddings
  mutable long embedded_ = 0, embedded_outside_ = 0, no_chip_ = 0, compared_ = 0;
  mutable long background_embedded_ = 0, background_lowered_ = 0;
};

// Registers the parts `siamese` (model reid-plain.pt) and `siamese-attn` (reid-attn.pt) and the
// configurations mht-ekf-siamese and mht-ekf-siamese-attn (mht, pixel-ekf + the part, fuser
// 0.5 / 0.5). Idempotent. Called by RegisterLearnedParts (learned_parts.h).
void RegisterSiameseParts();

}  // namespace skytrack::tracker::learned
