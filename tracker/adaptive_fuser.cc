#include "tracker/adaptive_fuser.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"

namespace skytrack::tracker {

std::array<double, kFusionFeatures> FusionFeatures(const FusionConditions& c) {
  const double h = std::isfinite(c.box_height_px) ? std::max(c.box_height_px, 1e-3) : 32.0;
  const double turn = std::isfinite(c.camera_turn_deg) ? std::max(c.camera_turn_deg, 0.0) : 0.0;
  return {1.0, std::clamp(std::log2(h / 32.0), -2.0, 3.0),
          std::min(std::max(c.frames_since_update, 0), 10) / 10.0, std::min(turn, 5.0) / 5.0};
}

void AdaptiveFusionWeights::Weights(const FusionConditions& c, double* kinematic,
                                    double* visual) const {
  const auto phi = FusionFeatures(c);
  double uk = 0, uv = 0;
  for (int j = 0; j < kFusionFeatures; ++j) {
    uk += kinematic_[size_t(j)] * phi[size_t(j)];
    uv += visual_[size_t(j)] * phi[size_t(j)];
  }
  const double scale = kinematic_[0] + visual_[0];
  if (!(scale > 0) || !std::isfinite(uk + uv)) {
    *kinematic = *visual = 0.5;
    return;
  }
  *kinematic = std::max(0.0, uk) / scale;
  *visual = std::max(0.0, uv) / scale;
}

AdaptiveFusionWeights ReadAdaptiveFusionWeights(const std::string& path) {
  CheckReadableFile(path);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("not JSON: ") + e.what() + " (written by skytrack calibrate-fuser)");
  }
  if (!j.is_object() || j.value("format", "") != "skytrack-fuser-weights")
    throw InputError({path, 0, 0}, "format", j.is_object() && j.contains("format") ? j.at("format").dump() : "",
                     "must be \"skytrack-fuser-weights\" (written by skytrack calibrate-fuser)");
  if (!j.contains("weights") || !j.at("weights").is_object())
    throw InputError({path, 0, 0}, "weights", "", "must be an object with \"kinematic\" and \"visual\"");
  std::array<double, kFusionFeatures> k{}, v{};
  for (const char* name : {"kinematic", "visual"}) {
    const std::string field = std::string("weights.") + name;
    const nlohmann::json& w = j.at("weights");
    if (!w.contains(name) || !w.at(name).is_array() || w.at(name).size() != size_t(kFusionFeatures))
      throw InputError({path, 0, 0}, field, w.contains(name) ? w.at(name).dump() : "",
                       "must be an array of " + std::to_string(kFusionFeatures) + " numbers");
    for (int i = 0; i < kFusionFeatures; ++i) {
      const nlohmann::json& x = w.at(name).at(size_t(i));
      if (!x.is_number() || !std::isfinite(x.get<double>()))
        throw InputError({path, 0, 0}, field + "[" + std::to_string(i) + "]", x.dump(), "must be a finite number");
      (std::string(name) == "kinematic" ? k : v)[size_t(i)] = x.get<double>();
    }
  }
  if (!(k[0] + v[0] > 0))
    throw InputError({path, 0, 0}, "weights.kinematic[0] + weights.visual[0]",
                     std::to_string(k[0] + v[0]), "must be > 0 (the weights at the reference conditions)");
  return AdaptiveFusionWeights(k, v);
}

nlohmann::json AdaptiveFusionWeightsJson(const AdaptiveFusionWeights& w) {
  return {{"kinematic", w.kinematic()}, {"visual", w.visual()},
          {"features", {"1", "clamp(log2(box_height_px / 32), -2, 3)",
                        "min(frames_since_update, 10) / 10", "min(camera_turn_deg, 5) / 5"}}};
}

const OptionTable<AdaptiveFuserOptions>& AdaptiveFuserOptionTable() {
  using O = AdaptiveFuserOptions;
  static const auto t = OptionTable<O>().File(
      "weights", &O::weights,
      "the fitted weights (skytrack calibrate-fuser): kinematic and visual weight per pair from "
      "the box height, frames since the last detection and the camera's turn");
  return t;
}

bool AdaptiveFuserOptions::IsValid(std::string* error) const {
  return AdaptiveFuserOptionTable().Check(*this, error);
}

}  // namespace skytrack::tracker
