#pragma once
// A re-identification model scored on a folder in the Market-1501 layout (`skytrack eval-reid`,
// and the model card of `skytrack train reid`), and its distance calibration; torch-free (the
// model runs through tracker/learned/embedder.h).
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/reid.h"
#include "learn/calibration.h"
#include "learn/train.h"
#include "tracker/learned/embedder.h"

namespace skytrack::learn {

struct ReidEvaluation {
  eval::ReidScores all;
  std::optional<eval::ReidScores> lookalike;  // when DIR/manifest.json names look-alike pairs
  // The queries whose camera drew a 1.75 m person in each of ReidSizeBands() (against the whole
  // gallery), when DIR/manifest.json is a skytrack dataset's; bands without queries left out.
  std::vector<std::pair<std::string, eval::ReidScores>> by_size;
  int query_images = 0, gallery_images = 0;
  // A frame-grey-world model's reference: "frame" (DIR/frame_colour.csv for every chip),
  // "chip" (no such file: each chip its own reference), "frame, chip where missing"; "none"
  // for other models. without_frame_colour: chips scored without their frame's colour.
  std::string colour_reference = "none";
  int without_frame_colour = 0;
};

// One query's ranking, for a user looking at what it was confused with.
struct RankedQuery {
  std::string query;             // file name
  int first_good_rank = 0;       // 1-based; 0 when no good gallery entry
  double average_precision = 0;
  std::vector<std::pair<std::string, float>> top;  // nearest non-junk gallery entries: name, distance
};

// A band of the drawn person height, [min_px, max_px).
struct SizeBand {
  std::string name;
  double min_px = 0, max_px = 0;
};
// under_20px, 20_to_30px, 30px_and_over.
const std::vector<SizeBand>& ReidSizeBands();

// Reads every image (InputError naming an unreadable one), cuts the whole image with
// tracker::CutChipPixels (resize to 100x100, 8-bit: the tracker's Observation::chip_pixels) and
// embeds in batches.
// frame_colours (file name -> the frame's mean colour, learn/market.h ReadFrameColours) is what
// a frame-grey-world model reads; a chip without a row is its own reference (counted in
// *without_frame_colour when the model reads frame colours).
tracker::learned::Embeddings EmbedImages(const tracker::learned::ChipEmbedder& embedder,
                                         const std::vector<std::string>& paths, int batch = 32,
                                         const std::map<std::string, cv::Scalar>* frame_colours = nullptr,
                                         int* without_frame_colour = nullptr);

// query/ against bounding_box_test/ under the Market-1501 protocol (eval/reid.h), Euclidean
// distance; and the same restricted to the queries of look-alike identities, and to those of
// each size band.
// With `ranked` given, also fills it with every query's ranking and its `top_k` nearest non-junk
// gallery entries.
ReidEvaluation EvaluateReidModel(const tracker::learned::ChipEmbedder& embedder,
                                 const std::string& data_dir,
                                 std::vector<RankedQuery>* ranked = nullptr, int top_k = 5);
// The same protocol on the training split's own identities (how well a model fits what it was
// trained on): per identity and camera with >= 2 chips the middle chip (by name) is the query,
// every other chip of the split the gallery; identities under one camera and those in
// `leave_out` (a training run's validation identities) are left out.
ReidEvaluation EvaluateOnTrainingSplit(const tracker::learned::ChipEmbedder& embedder,
                                       const std::string& data_dir, const std::set<int>& leave_out = {},
                                       std::vector<RankedQuery>* ranked = nullptr, int top_k = 5);
nlohmann::json ToJson(const ReidEvaluation& e);

// Distances of every pair of the images: same identity vs different identity, then the fit.
DistanceCalibration CalibrateDistances(const tracker::learned::ChipEmbedder& embedder,
                                       const std::vector<LabelledImage>& images);

}  // namespace skytrack::learn
