#include "tracker/parts.h"

#include <cmath>
#include <deque>
#include <iterator>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "tracker/fuser.h"
#include "tracker/gaussian.h"

namespace skytrack::tracker {

using mht::MakeMhtAssociator;
using mht::MhtOptions;

double GateChi2FromProbability(double p) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("GateChi2FromProbability: p must be in (0, 1)");
  // The CDF is increasing in q: bisection to double precision.
  double lo = 0, hi = 1;
  const auto cdf = [](double q) { return 1 - std::exp(-q / 2) * (1 + q / 2); };
  while (cdf(hi) < p) hi *= 2;
  for (int i = 0; i < 200 && lo < hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (cdf(mid) < p ? lo : hi) = mid;
  }
  return std::round(hi * 1e4) / 1e4;
}

namespace {

// Ranges and text shared by both EKFs.
const OptionRange kStd = OptionRange::AtLeast(0);
const OptionRange kPositive = OptionRange::Above(0);
const OptionRange kGateProbability = OptionRange::Closed(0.5, 0.999999);
constexpr const char* kGateDoc =
    "probability that the target's detection falls in the gate; the Mahalanobis gate is its "
    "chi-square (4 dof) quantile rounded to 4 decimals (0.99: 13.2767)";

const OptionTable<GreedyOptions>& GreedyTable() {
  static const auto t = OptionTable<GreedyOptions>()
      .Int("max_misses", &GreedyOptions::max_misses, OptionRange::Closed(0, 1000),
           "missed frames a track survives; it ends on the next one")
      .Int("min_hits", &GreedyOptions::min_hits, OptionRange::Closed(1, 1000),
           "detections a track needs to be output")
      .Bool("output_predicted_on_miss", &GreedyOptions::output_predicted_on_miss,
            "also output the predicted box on bridged missed frames (confidence 0)");
  return t;
}

const OptionTable<MhtOptions>& MhtTable() {
  static const auto t = OptionTable<MhtOptions>()
      .Int("n_scan", &MhtOptions::n_scan, OptionRange::Closed(0, 15),
           "N-scan pruning depth in frames (decisions are fixed N frames back)")
      .Int("max_leaves_per_tree", &MhtOptions::max_leaves_per_tree, OptionRange::Closed(1, 10000),
           "leaves kept per track tree after branching")
      .Real("detection_probability", &MhtOptions::detection_probability, OptionRange::Open(0, 1),
            "P_D, probability that a target is detected in a frame")
      .Bool("field_of_view_pd", &MhtOptions::field_of_view_pd,
            "P_D times the share of a leaf's predicted box inside the image (a track that has "
            "left the view neither pays for misses nor takes clutter at the edge)")
      .Real("min_detection_probability", &MhtOptions::min_detection_probability,
            OptionRange::Open(0, 1), "floor of that P_D (at most detection_probability)")
      .Real("log_new_target_vs_clutter", &MhtOptions::log_new_target_vs_clutter, OptionRange::Any(),
            "log(beta_NT / beta_FT): score of a new tree")
      .Real("confirm_score", &MhtOptions::confirm_score, OptionRange::Any(),
            "score a tree's selected leaf needs to be confirmed")
      .Int("confirm_hits", &MhtOptions::confirm_hits, OptionRange::Closed(1, 1000),
           "detections a tree's selected leaf needs to be confirmed")
      .Int("max_consecutive_misses", &MhtOptions::max_consecutive_misses, OptionRange::Closed(0, 1000),
           "misses after which a leaf's track ends")
      .Real("tentative_delete_score", &MhtOptions::tentative_delete_score, OptionRange::Any(),
            "a never-confirmed tree is deleted below this best score")
      .Int64("solver_node_budget", &MhtOptions::solver_node_budget, OptionRange::Closed(1, 1e12),
             "branch-and-bound nodes per frame for the exact global hypothesis (deterministic)")
      .Real("solver_budget_ms", &MhtOptions::solver_budget_ms, OptionRange::Closed(0, 1e9),
            "opt-in wall-clock safety net per frame, milliseconds (0: none; outputs then depend "
            "on machine speed)")
      .Bool("output_missed_frames", &MhtOptions::output_missed_frames,
            "also output boxes on frames the best path missed between two of its detections "
            "(confidence 0)")
      .Int("max_bridged_misses", &MhtOptions::max_bridged_misses, OptionRange::Closed(0, 1000),
           "longest gap (frames) whose boxes are output")
      .Bool("bridge_to_next_detection", &MhtOptions::bridge_to_next_detection,
            "those boxes: the comparator's prediction moved linearly to meet the detection "
            "after the gap (true) or the prediction alone (false)");
  return t;
}

const OptionTable<PixelEkfOptions>& PixelEkfTable() {
  using O = PixelEkfOptions;
  static const auto t = OptionTable<O>()
      .Real("meas_pos_std_px", &O::meas_pos_std_px, kPositive, "measurement noise of the centre, px")
      .Real("meas_pos_std_frac", &O::meas_pos_std_frac, kStd, "... plus this fraction of the box height")
      .Real("meas_size_std_px", &O::meas_size_std_px, kPositive, "measurement noise of the size, px")
      .Real("meas_size_std_frac", &O::meas_size_std_frac, kStd, "... plus this fraction of the box height")
      .Real("accel_pos_std_px_s2", &O::accel_pos_std_px_s2, kStd, "white acceleration of the centre, px/s^2")
      .Real("accel_pos_std_frac_s2", &O::accel_pos_std_frac_s2, kStd, "... plus this fraction of the box height per s^2")
      .Real("accel_size_std_px_s2", &O::accel_size_std_px_s2, kStd, "white acceleration of the size, px/s^2")
      .Real("accel_size_std_frac_s2", &O::accel_size_std_frac_s2, kStd, "... plus this fraction of the box height per s^2")
      .Real("init_vel_std_px_s", &O::init_vel_std_px_s, kStd, "initial velocity std of a new track, px/s")
      .Real("init_vel_std_frac_s", &O::init_vel_std_frac_s, kStd, "... plus this fraction of the box height per s")
      .Real("init_size_rate_std_px_s", &O::init_size_rate_std_px_s, kStd, "initial size-rate std, px/s")
      .Real("init_size_rate_std_frac_s", &O::init_size_rate_std_frac_s, kStd, "... plus this fraction of the box height per s")
      .Bool("per_axis_noise", &O::per_axis_noise, "horizontal axes scale with the width, vertical with the height")
      .RealVia("gate_probability", 0.99, kGateProbability, kGateDoc,
               [](O* o, double p) { o->gate_chi2 = GateChi2FromProbability(p); });
  return t;
}

const OptionTable<GeoEkfOptions>& GeoEkfTable() {
  using O = GeoEkfOptions;
  static const auto t = OptionTable<O>()
      .Real("accel_std_m_s2", &O::accel_std_m_s2, kStd, "white acceleration on the ground, m/s^2")
      .Real("size_rate_std_m_sqrt_s", &O::size_rate_std_m_sqrt_s, kStd, "random walk of the size in metres, per sqrt(s)")
      .Real("init_speed_std_m_s", &O::init_speed_std_m_s, kPositive, "initial speed std per axis of a new track of a person, m/s")
      .Real("init_speed_std_vehicle_m_s", &O::init_speed_std_vehicle_m_s, kPositive, "the same for a track started by a vehicle-class detection (MOT17 classes 3-6), m/s")
      .Real("max_range_m", &O::max_range_m, kPositive, "placement range when the foot ray misses the ground, m")
      .Real("meas_pos_std_px", &O::meas_pos_std_px, kPositive, "measurement noise of the foot point, px")
      .Real("meas_pos_std_frac", &O::meas_pos_std_frac, kStd, "... plus this fraction of the box height")
      .Real("meas_size_std_px", &O::meas_size_std_px, kPositive, "measurement noise of the size, px")
      .Real("meas_size_std_frac", &O::meas_size_std_frac, kStd, "... plus this fraction of the box height")
      .RealVia("gate_probability", 0.99, kGateProbability, kGateDoc,
               [](O* o, double p) { o->gate_chi2 = GateChi2FromProbability(p); });
  return t;
}

const OptionTable<SsdOptions>& SsdTable() {
  static const auto t = OptionTable<SsdOptions>()
      .Int("gallery_size", &SsdOptions::gallery_size, OptionRange::Closed(1, 100),
           "most recent chips kept per track")
      .Real("sigma2", &SsdOptions::sigma2, kPositive, "scale of SSD/N in the likelihood")
      .Real("null_ssd_per_value", &SsdOptions::null_ssd_per_value, kStd, "SSD/N at which the llr is 0");
  return t;
}

const OptionTable<FuserWeights>& FuserTable() {
  static const auto t = OptionTable<FuserWeights>()
      .Real("kinematic_weight", &FuserWeights::kinematic_weight, OptionRange::Closed(0, 1),
            "weight of the kinematic comparator's log-likelihoods")
      .Real("visual_weight", &FuserWeights::visual_weight, OptionRange::Closed(0, 1),
            "weight of the visual comparator's log-likelihoods");
  return t;
}

std::vector<PartDefinition> BuiltInParts() {
  std::vector<PartDefinition> parts;
  {
    PartDefinition p{"greedy", PartRole::kAssociator, "greedy association (the paper's baseline)",
                     GreedyTable().specs(), nullptr, nullptr};
    p.make_associator = [](const OptionValues& v, std::unique_ptr<SignatureComparator> c) {
      return MakeGreedyAssociator(ReadGreedyOptions(v), std::move(c));
    };
    parts.push_back(std::move(p));
  }
  {
    PartDefinition p{"mht", PartRole::kAssociator, "track-oriented multiple hypothesis tracking",
                     MhtTable().specs(), nullptr, nullptr};
    p.make_associator = [](const OptionValues& v, std::unique_ptr<SignatureComparator> c) {
      return MakeMhtAssociator(ReadMhtOptions(v), std::move(c));
    };
    parts.push_back(std::move(p));
  }
  {
    PartDefinition p{"pixel-ekf", PartRole::kKinematic,
                     "constant-velocity EKF on the box centre and size in pixels",
                     PixelEkfTable().specs(), nullptr, nullptr};
    p.make_comparator = [](const OptionValues& v, const PartContext&) {
      return std::make_unique<PixelEkfComparator>(ReadPixelEkfOptions(v));
    };
    parts.push_back(std::move(p));
  }
  {
    PartDefinition p{"geo-ekf", PartRole::kKinematic,
                     "EKF on the ground through each frame's metadata camera; the pixel EKF "
                     "(with this part's measurement noise and gate) on a sequence without "
                     "metadata.csv, said once on stderr and counted as geoekf_fallback_pixel: 1",
                     GeoEkfTable().specs(), nullptr, nullptr};
    p.make_comparator = [](const OptionValues& v,
                           const PartContext& ctx) -> std::unique_ptr<SignatureComparator> {
      const GeoEkfOptions geo = ReadGeoEkfOptions(v);
      const TrackerContext& tc = *ctx.tracker;
      if (!tc.has_metadata) {
        std::cerr << "warning: " << ctx.configuration << ": sequence"
                  << (tc.info.name.empty() ? "" : " " + tc.info.name)
                  << " has no metadata.csv; using the pixel EKF instead of the geo EKF\n";
        if (ctx.extra_stats) (*ctx.extra_stats)["geoekf_fallback_pixel"] = 1;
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
                     SsdTable().specs(), nullptr, nullptr};
    p.make_comparator = [](const OptionValues& v, const PartContext&) {
      return std::make_unique<SsdComparator>(ReadSsdOptions(v));
    };
    parts.push_back(std::move(p));
  }
  parts.push_back({"fuser", PartRole::kFuser,
                   "similarity fuser: weighted sum of the kinematic (gates) and visual scores",
                   FuserTable().specs(), nullptr, nullptr});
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
  }
  return "?";
}

void RegisterPart(PartDefinition part) {
  if (part.name.empty()) throw std::invalid_argument("RegisterPart: empty name");
  if (part.name.find('.') != std::string::npos)
    throw std::invalid_argument("RegisterPart: " + part.name + ": a name has no '.'");
  if (FindPart(part.name)) throw std::invalid_argument("RegisterPart: " + part.name + " exists");
  if (part.role == PartRole::kFuser) throw std::invalid_argument("RegisterPart: the fuser is built in");
  if (part.role == PartRole::kAssociator ? !part.make_associator : !part.make_comparator)
    throw std::invalid_argument("RegisterPart: " + part.name + ": no factory for its role");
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

GreedyOptions ReadGreedyOptions(const OptionValues& v) { return GreedyTable().Read(v); }
MhtOptions ReadMhtOptions(const OptionValues& v) { return MhtTable().Read(v); }
PixelEkfOptions ReadPixelEkfOptions(const OptionValues& v) { return PixelEkfTable().Read(v); }
GeoEkfOptions ReadGeoEkfOptions(const OptionValues& v) { return GeoEkfTable().Read(v); }
SsdOptions ReadSsdOptions(const OptionValues& v) { return SsdTable().Read(v); }
FuserWeights ReadFuserWeights(const OptionValues& v) { return FuserTable().Read(v); }

}  // namespace skytrack::tracker
