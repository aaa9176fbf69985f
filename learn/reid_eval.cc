#include "learn/reid_eval.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <utility>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "learn/market.h"
#include "tracker/sequence.h"

namespace skytrack::learn {
namespace {

using tracker::learned::EuclideanDistance;

nlohmann::json ScoresJson(const eval::ReidScores& s) {
  return {{"rank1", s.rank1}, {"rank5", s.rank5}, {"rank10", s.rank10}, {"mAP", s.mAP},
          {"queries", s.queries}, {"skipped_queries", s.skipped_queries}};
}

// DIR/manifest.json, or null without one.
nlohmann::json ReadManifest(const std::string& data_dir) {
  const std::string path = (std::filesystem::path(data_dir) / "manifest.json").string();
  if (!std::filesystem::is_regular_file(path)) return nullptr;
  std::ifstream in(path);
  nlohmann::json m;
  try {
    in >> m;
  } catch (const std::exception& e) {
    throw InputError(path, std::string("not valid JSON: ") + e.what());
  }
  return m;
}

// Identities of the look-alike pairs of the manifest; none without them.
std::optional<std::set<int>> LookAlikes(const nlohmann::json& m, const std::string& path) {
  if (!m.is_object() || !m.contains("lookalike_pairs") || !m["lookalike_pairs"].is_array())
    return std::nullopt;
  std::set<int> ids;
  for (const auto& pair : m["lookalike_pairs"]) {
    if (!pair.is_array()) throw InputError(path, "lookalike_pairs: each entry must be [id, id]");
    for (const auto& id : pair) {
      if (!id.is_number_integer()) throw InputError(path, "lookalike_pairs: ids must be integers");
      ids.insert(id.get<int>());
    }
  }
  return ids;
}

// The height at which each (group, camera) of a skytrack dataset's manifest draws a 1.75 m
// person, and each identity's group; both empty for other manifests (another format).
struct DrawnHeights {
  std::map<int, int> group_of;
  std::map<std::pair<int, int>, double> height_px;  // (group, camera)

  const double* Find(int identity, int camera) const {
    const auto g = group_of.find(identity);
    if (g == group_of.end()) return nullptr;
    const auto h = height_px.find({g->second, camera});
    return h == height_px.end() ? nullptr : &h->second;
  }
};

DrawnHeights ReadDrawnHeights(const nlohmann::json& m, const std::string& path) {
  DrawnHeights d;
  if (!m.is_object() || (m.value("format", std::string()) != "skytrack-reid-dataset-1" && m.value("format", std::string()) != "skytrack-reid-sequences-1")) return d;
  try {
    for (const auto& p : m.at("identities")) d.group_of[p.at("id").get<int>()] = p.at("group").get<int>();
    for (const auto& c : m.at("cameras"))
      d.height_px[{c.at("group").get<int>(), c.at("camera").get<int>()}] =
          c.at("person_height_px").get<double>();
  } catch (const std::exception& e) {
    throw InputError(path, std::string("identities[].group or cameras[].group, camera, "
                                       "person_height_px: ") + e.what());
  }
  return d;
}

}  // namespace

const std::vector<SizeBand>& ReidSizeBands() {
  static const std::vector<SizeBand> bands = {
      {"under_20px", 0, 20}, {"20_to_30px", 20, 30}, {"30px_and_over", 30, 1e9}};
  return bands;
}

tracker::learned::Embeddings EmbedImages(const tracker::learned::ChipEmbedder& embedder,
                                         const std::vector<std::string>& paths, int batch,
                                         const std::map<std::string, cv::Scalar>* frame_colours,
                                         int* without_frame_colour) {
  tracker::learned::Embeddings out;
  out.dim = embedder.dim();
  for (size_t i = 0; i < paths.size(); i += size_t(batch)) {
    std::vector<cv::Mat> chips;
    std::vector<cv::Scalar> means;
    for (size_t j = i; j < std::min(paths.size(), i + size_t(batch)); ++j) {
      const cv::Mat img = cv::imread(paths[j], cv::IMREAD_COLOR);
      if (img.empty()) throw InputError(paths[j], "cannot read the image");
      chips.push_back(tracker::CutChipPixels(img, {0, 0, double(img.cols), double(img.rows)}));
      cv::Scalar m(0, 0, 0);  // unknown: the chip is its own reference
      if (frame_colours) {
        const auto it = frame_colours->find(std::filesystem::path(paths[j]).filename().string());
        if (it != frame_colours->end()) m = it->second;
      }
      if (m[0] == 0 && m[1] == 0 && m[2] == 0 && without_frame_colour && embedder.needs_frame_colour())
        ++*without_frame_colour;
      means.push_back(m);
    }
    const tracker::learned::Embeddings e = embedder.Embed(chips, means);
    out.data.insert(out.data.end(), e.data.begin(), e.data.end());
    out.rows += e.rows;
  }
  return out;
}

namespace {

// Scores `query` against `gallery` (Market-1501 protocol), the look-alike subset and the size
// bands by DIR/manifest.json.
ReidEvaluation Score(const tracker::learned::ChipEmbedder& embedder, const std::string& data_dir,
                     const std::vector<MarketImage>& query, const std::vector<MarketImage>& gallery,
                     std::vector<RankedQuery>* ranked, int top_k) {
  std::vector<std::string> qp, gp;
  std::vector<eval::ReidEntry> qe, ge;
  for (const auto& im : query) qp.push_back(im.path), qe.push_back({im.name.identity, im.name.camera});
  for (const auto& im : gallery) gp.push_back(im.path), ge.push_back({im.name.identity, im.name.camera});
  const std::map<std::string, cv::Scalar> colours = ReadFrameColours(data_dir);
  ReidEvaluation r;
  const auto qv = EmbedImages(embedder, qp, 32, &colours, &r.without_frame_colour);
  const auto gv = EmbedImages(embedder, gp, 32, &colours, &r.without_frame_colour);
  r.colour_reference = !embedder.needs_frame_colour() ? "none"
                       : r.without_frame_colour == 0  ? "frame"
                       : r.without_frame_colour == int(qp.size() + gp.size()) ? "chip"
                                                                               : "frame, chip where missing";
  std::vector<float> d(qe.size() * ge.size());
  for (int q = 0; q < qv.rows; ++q)
    for (int g = 0; g < gv.rows; ++g)
      d[size_t(q) * ge.size() + size_t(g)] = EuclideanDistance(qv.row(q), gv.row(g), qv.dim);
  r.query_images = static_cast<int>(qe.size());
  r.gallery_images = static_cast<int>(ge.size());
  r.all = eval::EvaluateReid(qe, ge, d);
  if (ranked) {
    ranked->clear();
    const auto file_name = [](const MarketImage& im) { return std::filesystem::path(im.path).filename().string(); };
    for (size_t q = 0; q < qe.size(); ++q) {
      const float* row = d.data() + q * ge.size();
      const eval::QueryResult qr = eval::EvaluateQuery(qe[q], ge, row, top_k);
      RankedQuery rq{file_name(query[q]), qr.first_good_rank, qr.average_precision, {}};
      for (int g : qr.nearest) rq.top.emplace_back(file_name(gallery[size_t(g)]), row[g]);
      ranked->push_back(std::move(rq));
    }
  }
  const nlohmann::json manifest = ReadManifest(data_dir);
  const std::string manifest_path = (std::filesystem::path(data_dir) / "manifest.json").string();
  if (const auto look = LookAlikes(manifest, manifest_path); look && !look->empty()) {
    std::vector<bool> use(qe.size());
    for (size_t q = 0; q < qe.size(); ++q) use[q] = look->count(qe[q].identity) > 0;
    r.lookalike = eval::EvaluateReid(qe, ge, d, use);
  }
  if (const DrawnHeights heights = ReadDrawnHeights(manifest, manifest_path); !heights.height_px.empty()) {
    for (const SizeBand& band : ReidSizeBands()) {
      std::vector<bool> use(qe.size());
      int n = 0;
      for (size_t q = 0; q < qe.size(); ++q) {
        const double* h = heights.Find(qe[q].identity, qe[q].camera);
        use[q] = h && *h >= band.min_px && *h < band.max_px;
        n += use[q];
      }
      if (n > 0) r.by_size.emplace_back(band.name, eval::EvaluateReid(qe, ge, d, use));
    }
  }
  return r;
}

}  // namespace

ReidEvaluation EvaluateReidModel(const tracker::learned::ChipEmbedder& embedder,
                                 const std::string& data_dir, std::vector<RankedQuery>* ranked,
                                 int top_k) {
  const std::vector<MarketImage> query = ReadMarketSplit(data_dir, kQueryDir);
  const std::vector<MarketImage> gallery = ReadMarketSplit(data_dir, kGalleryDir);
  if (query.empty()) throw InputError((std::filesystem::path(data_dir) / kQueryDir).string(), "no query images");
  if (gallery.empty()) throw InputError((std::filesystem::path(data_dir) / kGalleryDir).string(), "no gallery images");
  return Score(embedder, data_dir, query, gallery, ranked, top_k);
}

ReidEvaluation EvaluateOnTrainingSplit(const tracker::learned::ChipEmbedder& embedder,
                                       const std::string& data_dir, const std::set<int>& leave_out,
                                       std::vector<RankedQuery>* ranked, int top_k) {
  std::map<std::pair<int, int>, std::vector<MarketImage>> by;  // (identity, camera), by name
  for (MarketImage& im : ReadMarketSplit(data_dir, kTrainDir))
    if (im.name.identity > 0 && !leave_out.count(im.name.identity))
      by[{im.name.identity, im.name.camera}].push_back(std::move(im));
  std::map<int, int> cameras_of;
  for (const auto& [key, list] : by) ++cameras_of[key.first];
  std::vector<MarketImage> query, gallery;
  for (auto& [key, list] : by) {
    if (cameras_of[key.first] < 2) continue;  // no other camera to find it under
    for (size_t i = 0; i < list.size(); ++i)
      (list.size() >= 2 && i == list.size() / 2 ? query : gallery).push_back(list[i]);
  }
  if (query.empty())
    throw InputError((std::filesystem::path(data_dir) / kTrainDir).string(),
                     "no identity with 2 chips under a camera and a second camera");
  return Score(embedder, data_dir, query, gallery, ranked, top_k);
}

nlohmann::json ToJson(const ReidEvaluation& e) {
  nlohmann::json j = ScoresJson(e.all);
  j["query_images"] = e.query_images;
  if (e.colour_reference != "none") {
    j["colour_reference"] = e.colour_reference;
    j["chips_without_frame_colour"] = e.without_frame_colour;
  }
  j["gallery_images"] = e.gallery_images;
  j["lookalike"] = e.lookalike ? ScoresJson(*e.lookalike) : nlohmann::json(nullptr);
  if (!e.by_size.empty()) {
    nlohmann::json s = nlohmann::json::object();
    for (const auto& [name, scores] : e.by_size) s[name] = ScoresJson(scores);
    j["by_size"] = s;
  }
  return j;
}

DistanceCalibration CalibrateDistances(const tracker::learned::ChipEmbedder& embedder,
                                       const std::vector<LabelledImage>& images) {
  std::vector<std::string> paths;
  for (const auto& im : images) paths.push_back(im.path);
  const std::map<std::string, cv::Scalar> colours =
      images.empty() ? std::map<std::string, cv::Scalar>{}
                     : ReadFrameColours(std::filesystem::path(images.front().path).parent_path().parent_path().string());
  const auto e = EmbedImages(embedder, paths, 32, &colours);
  std::vector<double> same, different;
  for (int i = 0; i < e.rows; ++i)
    for (int j = i + 1; j < e.rows; ++j)
      (images[size_t(i)].identity == images[size_t(j)].identity ? same : different)
          .push_back(EuclideanDistance(e.row(i), e.row(j), e.dim));
  return FitDistanceCalibration(same, different);
}

}  // namespace skytrack::learn
