#include "tracker/parts.h"

#include <cmath>
#include <deque>
#include <iterator>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "core/error.h"
#include "tracker/adaptive_fuser.h"
#include "tracker/fuser.h"
#include "tracker/gaussian.h"

namespace skytrack::tracker {

using mht::MakeMhtAssociator;
using mht::MhtOptionTable;
using mht::MhtOptions;

const OptionTable<FuserWeights>& FuserOptionTable() {
  static const auto t = OptionTable<FuserWeights>()
      .Real("kinematic_weight", &FuserWeights::kinematic_weight, OptionRange::Closed(0, 1),
            "weight of the kinematic comparator's log-likelihoods")
      .Real("visual_weight", &FuserWeights::visual_weight, OptionRange::Closed(0, 1),
            "weight of the visual comparator's log-likelihoods");
  return t;
}

bool FuserWeights::IsValid(std::string* error) const {
  return FuserOptionTable().Check(*this, error);
}

namespace {

std::vector<PartDefinition> BuiltInParts() {
  std::vector<PartDefinition> parts;
  {
    PartDefinition p{"greedy", PartRole::kAssociator, "greedy association (the paper's baseline)",
                     GreedyOptionTable().specs(), nullptr, nullptr, nullptr};
    p.check_options = [](const OptionValues& v, std::string* e) { return ReadGreedyOptions(v).IsValid(e); };
    p.make_associator = [](const OptionValues& v, std::unique_ptr<SignatureComparator> c) {
      return MakeGreedyAssociator(ReadGreedyOptions(v), std::move(c));
    };
    parts.push_back(std::move(p));
  }
  {
    PartDefinition p{"mht", PartRole::kAssociator, "track-oriented multiple hypothesis tracking",
                     MhtOptionTable().specs(), nullptr, nullptr, nullptr};
    p.check_options = [](const OptionValues& v, std::string* e) { return ReadMhtOptions(v).IsValid(e); };
    p.make_associator = [](const OptionValues& v, std::unique_ptr<SignatureComparator> c) {
      return MakeMhtAssociator(ReadMhtOptions(v), std::move(c));
    };
    parts.push_back(std::move(p));
  }
  {
    PartDefinition p{"pixel-ekf", PartRole::kKinematic,
                     "constant-velocity EKF on the box centre and size in pixels",
                     PixelEkfOptionTable().specs(), nullptr, nullptr, nullptr};
    p.check_options = [](const OptionValues& v, std::string* e) { return ReadPixelEkfOptions(v).IsValid(e); };
    p.make_comparator = [](const OptionValues& v, const PartContext&) {
      return std::make_unique<PixelEkfComparator>(ReadPixelEkfOptions(v));
    };
    parts.push_back(std::move(p));
  }
  {
    PartDefinition p{"geo-ekf", PartRole::kKinematic,
                     "EKF on the ground through each frame's metadata camera; the pixel EKF "
                     "(with this part's measurement noise and gate) on a sequence without "
                     "metadata.csv, said once on stderr and counted as geo_ekf_fallback_pixel: 1",
                     GeoEkfOptionTable().specs(), nullptr, nullptr, nullptr};
    p.check_options = [](const OptionValues& v, std::string* e) { return ReadGeoEkfOptions(v).IsValid(e); };
    p.make_comparator = [](const OptionValues& v,
                           const PartContext& ctx) -> std::unique_ptr<SignatureComparator> {
      const GeoEkfOptions geo = ReadGeoEkfOptions(v);
      const TrackerContext& tc = *ctx.tracker;
      if (!tc.has_metadata) {
        std::cerr << "warning: " << ctx.configuration << ": sequence"
                  << (tc.info.name.empty() ? "" : " " + tc.info.name)
                  << " has no metadata.csv; using the pixel EKF instead of the geo EKF\n";
        if (ctx.extra_stats) (*ctx.extra_stats)["geo_ekf_fallback_pixel"] = 1;
        PixelEkfOptions pixel;
        pixel.meas_pos_std_px = geo.meas_pos_std_px;
        pixel.meas_pos_std_frac = geo.meas_pos_std_frac;
        pixel.meas_size_std_px = geo.meas_size_std_px;
        pixel.meas_size_std_frac = geo.meas_size_std_frac;
        pixel.gate_chi2 = geo.gate_chi2;
        return std::make_unique<PixelEkfComparator>(pixel);
      }
      std::optional<geometry::Geodetic> anchor;
      // The first row's frame centre anchors the local frame; a first frame that looks above
      // the horizon (no frame centre) leaves it to the first row that has one.
      const FrameMetadata* md0 = tc.first_metadata;
      if (md0 && std::isfinite(md0->frame_center_latitude_deg) &&
          std::isfinite(md0->frame_center_longitude_deg) && std::isfinite(md0->frame_center_elevation_m)) {
        anchor = geometry::Geodetic{tc.first_metadata->frame_center_latitude_deg,
                                    tc.first_metadata->frame_center_longitude_deg,
                                    tc.first_metadata->frame_center_elevation_m};
      }
      return std::make_unique<GeoEkfComparator>(geo, anchor);
    };
    parts.push_back(std::move(p));
  }
  {
    PartDefinition p{"ssd", PartRole::kVisual,
                     "chip sum of squared differences against the track's recent chips",
                     SsdOptionTable().specs(), nullptr, nullptr, nullptr};
    p.check_options = [](const OptionValues& v, std::string* e) { return ReadSsdOptions(v).IsValid(e); };
    p.make_comparator = [](const OptionValues& v, const PartContext&) {
      return std::make_unique<SsdComparator>(ReadSsdOptions(v));
    };
    parts.push_back(std::move(p));
  }
  {
    PartDefinition p{"fuser", PartRole::kFuser,
                     "similarity fuser: weighted sum of the kinematic (gates) and visual scores",
                     FuserOptionTable().specs(), nullptr, nullptr,
                     [](const OptionValues& v, std::string* e) { return ReadFuserWeights(v).IsValid(e); }};
    p.make_fuser = [](const OptionValues& v, std::unique_ptr<SignatureComparator> kinematic,
                      std::unique_ptr<SignatureComparator> visual, const PartContext&) {
      const FuserWeights w = ReadFuserWeights(v);
      return MakeKinematicVisualFuser(std::move(kinematic), std::move(visual), w.kinematic_weight,
                                      w.visual_weight);
    };
    parts.push_back(std::move(p));
  }
  {
    PartDefinition p{"adaptive-fuser", PartRole::kFuser,
                     "adaptive similarity fuser: the kinematic and visual weights of each pair from "
                     "its box height, frames since the last detection and the camera's turn, "
                     "fitted on tracklets (skytrack calibrate-fuser)",
                     AdaptiveFuserOptionTable().specs(), nullptr, nullptr,
                     [](const OptionValues& v, std::string* e) {
                       return AdaptiveFuserOptionTable().Read(v).IsValid(e);
                     }};
    p.make_fuser = [](const OptionValues& v, std::unique_ptr<SignatureComparator> kinematic,
                      std::unique_ptr<SignatureComparator> visual, const PartContext& pc) {
      const AdaptiveFuserOptions o = AdaptiveFuserOptionTable().Read(v);
      if (o.weights.empty())
        throw InputError({"", 0, 0}, "adaptive-fuser.weights", "",
                         "configuration " + pc.configuration +
                             ": must name a weights file (skytrack calibrate-fuser)");
      auto model = std::make_shared<AdaptiveFusionWeights>(ReadAdaptiveFusionWeights(o.weights));
      std::vector<SimilarityFuser::Child> children;
      children.push_back({std::move(kinematic), 0.5, true});
      children.push_back({std::move(visual), 0.5, false});
      return std::make_unique<SimilarityFuser>(std::move(children), std::move(model));
    };
    parts.push_back(std::move(p));
  }
  parts.push_back({"reacquire", PartRole::kStage,
                   "re-acquisition: a confirmed track that ended leaves its identity (class, ground "
                   "state, appearance) in a store; a newly confirmed track within reach that matches "
                   "it (calibrated llr above the threshold, one-to-one) takes its id",
                   ReacquireOptionTable().specs(), nullptr, nullptr,
                   [](const OptionValues& v, std::string* e) { return ReadReacquireOptions(v).IsValid(e); }});
  return parts;
}

// A deque: pointers to registered parts stay valid when more are added.
std::deque<PartDefinition>& Registry() {
  static std::deque<PartDefinition> registry = [] {
    std::vector<PartDefinition> built_in = BuiltInParts();
    return std::deque<PartDefinition>(std::make_move_iterator(built_in.begin()),
                                      std::make_move_iterator(built_in.end()));
  }();
  return registry;
}

}  // namespace

std::string PartRoleName(PartRole role) {
  switch (role) {
    case PartRole::kAssociator: return "associator";
    case PartRole::kKinematic: return "kinematic";
    case PartRole::kVisual: return "visual";
    case PartRole::kFuser: return "fuser";
    case PartRole::kStage: return "stage";
  }
  return "?";
}

void RegisterPart(PartDefinition part) {
  if (part.name.empty()) throw std::invalid_argument("RegisterPart: empty name");
  if (part.name.find('.') != std::string::npos)
    throw std::invalid_argument("RegisterPart: " + part.name + ": a name has no '.'");
  if (FindPart(part.name)) throw std::invalid_argument("RegisterPart: " + part.name + " exists");
  if (part.role == PartRole::kStage) throw std::invalid_argument("RegisterPart: stages are built in");
  const bool has_factory = part.role == PartRole::kAssociator ? bool(part.make_associator)
                           : part.role == PartRole::kFuser    ? bool(part.make_fuser)
                                                              : bool(part.make_comparator);
  if (!has_factory) throw std::invalid_argument("RegisterPart: " + part.name + ": no factory for its role");
  Registry().push_back(std::move(part));
}

const PartDefinition* FindPart(const std::string& name) {
  for (const PartDefinition& p : Registry())
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<const PartDefinition*> ListParts() {
  std::vector<const PartDefinition*> out;
  for (const PartDefinition& p : Registry()) out.push_back(&p);
  return out;
}

GreedyOptions ReadGreedyOptions(const OptionValues& v) { return GreedyOptionTable().Read(v); }
MhtOptions ReadMhtOptions(const OptionValues& v) { return MhtOptionTable().Read(v); }
PixelEkfOptions ReadPixelEkfOptions(const OptionValues& v) { return PixelEkfOptionTable().Read(v); }
GeoEkfOptions ReadGeoEkfOptions(const OptionValues& v) { return GeoEkfOptionTable().Read(v); }
SsdOptions ReadSsdOptions(const OptionValues& v) { return SsdOptionTable().Read(v); }
FuserWeights ReadFuserWeights(const OptionValues& v) { return FuserOptionTable().Read(v); }
ReacquireOptions ReadReacquireOptions(const OptionValues& v) { return ReacquireOptionTable().Read(v); }

}  // namespace skytrack::tracker
