#pragma once
// The scene randomizer shared by the simulated datasets: `skytrack dataset reid`
// (learn/reid_dataset.h) draws its identities, lighting, image effects and grounds here, and
// `skytrack dataset tracklets` (learn/tracklets.h) draws whole scenes (DrawTrackletScene).
// No torch, no files: every function turns draws of the caller's generator into scenario values,
// with the portable uniforms of sim/pipeline/random.h, in a fixed order (documented per function:
// the re-identification dataset's bytes depend on it).
// The ranges are listed in docs/tracklets.md ("The randomizer").
#include <algorithm>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "scenario/scenario.h"
#include "sim/pipeline/random.h"

namespace skytrack::learn {

using sim::pipeline::Rng;

// The height the camera zoom is drawn for: a person of this height is the drawn pixel height.
inline constexpr double kReferenceHeight_m = 1.75;

// Uniform in [lo, hi): one draw.
double U(Rng& rng, double lo, double hi);
// Uniform integer in [0, n), n >= 1: one draw.
int UniformIndex(Rng& rng, int n);

// Fisher-Yates with Uniform01 (portable): size() - 1 draws.
template <typename T>
void Shuffle(Rng& rng, std::vector<T>* v) {
  for (size_t i = v->size(); i > 1; --i) {
    const size_t j = std::min(i - 1, static_cast<size_t>(sim::pipeline::Uniform01(rng) * double(i)));
    std::swap((*v)[i - 1], (*v)[j]);
  }
}

// A garment or paint colour: a value level first (so dark and light are both common), then each
// channel (7 draws).
scenario::Colour RandomColour(Rng& rng);
// Each channel moved by at most 0.04, clamped to [0, 1] (3 draws).
scenario::Colour Nudge(Rng& rng, const scenario::Colour& c);

// How varied the drawn looks are.
//   kBasic: the first datasets' looks (the DeepEKF training sequences keep them): RandomColour
//     garments and paint, hat, skin, height, build.
//   kRich: what the re-identification dataset draws by default: garments and paint from a
//     palette of neutrals and saturated hues (ClothingColour), long or short sleeves, backpacks,
//     hair and its colour, shoes.
enum class LookStyle { kBasic, kRich };
// "basic" / "rich"; false for another name.
bool ParseLookStyle(const std::string& name, LookStyle* style);
const char* LookStyleName(LookStyle style);

// A garment or paint colour of the rich looks: 30 % neutral (black, greys, white: saturation
// below 0.1), else a uniform hue at saturation [0.3, 0.95) and value [0.15, 0.95) (4 draws).
scenario::Colour ClothingColour(Rng& rng);

// What an entity looks like: kind, mesh ("" = the kind's default) and appearance.
struct EntityLook {
  scenario::EntityKind kind = scenario::EntityKind::kWalker;
  std::string mesh;
  scenario::Appearance appearance;
};

// A vehicle with probability vehicle_fraction (truck 30 %, car 70 %, a paint colour), else a
// walker or runner (50 / 50) with DrawPersonAppearance.
EntityLook DrawLook(Rng& rng, double vehicle_fraction, LookStyle style = LookStyle::kBasic);
// Basic: shirt, trousers, skin tone (dark to light), hat (30 %) and its colour, height
// [1.5, 1.95] m, build [0.8, 1.25]. Rich: the same skin, height and build, ClothingColour
// garments, hat (25 %), long sleeves (50 %), a backpack (35 %) in a ClothingColour, hair (85 %)
// in a natural colour (black, browns, blond, red, grey), shoes dark (60 %) or a ClothingColour.
void DrawPersonAppearance(Rng& rng, scenario::Appearance* look,
                          LookStyle style = LookStyle::kBasic);
// Truck (30 %) or car and a paint colour (RandomColour, or ClothingColour when rich); sets kind,
// mesh and body.
void DrawVehicleLook(Rng& rng, EntityLook* look, LookStyle style = LookStyle::kBasic);
// The look-alike of `a`: the same kind, mesh, hat, sleeves, bag and hair, every colour nudged
// (Nudge), height and build moved by at most 0.04 (17 draws; rich: 26, the bag, hair and shoe
// colours too).
EntityLook LookAlike(Rng& rng, const EntityLook& a, LookStyle style = LookStyle::kBasic);

// Sun azimuth [0, 360), elevation [20, 80) deg, intensity [0.6, 1.4), ambient [0.2, 0.6)
// (4 draws).
scenario::LightingSpec DrawLighting(Rng& rng);

// The image effects of a camera: motion blur (30 %: 1-4 px at an angle), sensor noise (50 %:
// sigma 1-8) and an illumination change (50 %: gain 0.7-1.3, tint 0.9-1.1 per channel).
struct ImageEffectsDraw {
  double blur_px = 0, blur_angle_deg = 0;  // blur_px 0: none
  double noise_sigma = 0;                   // 0: none
  double gain = 1;                          // 1 (and tint 1): none
  scenario::Colour tint = {1, 1, 1};
};
ImageEffectsDraw DrawImageEffects(Rng& rng);
// The effects as scenario events over frames [first, last], in the order blur, noise,
// illumination; none for an effect that was not drawn.
scenario::EventSpec MotionBlurEvent(const ImageEffectsDraw& fx, int first_frame, int last_frame);
scenario::EventSpec SensorNoiseEvent(const ImageEffectsDraw& fx, int first_frame, int last_frame);
scenario::EventSpec IlluminationEvent(const ImageEffectsDraw& fx, int first_frame, int last_frame);
void AppendEffectEvents(const ImageEffectsDraw& fx, int first_frame, int last_frame,
                        std::vector<scenario::EventSpec>* events);

// Ground texture (grass, dirt, asphalt) and colour (4 draws).
struct GroundDraw {
  std::string texture;
  scenario::Colour colour = {0.3, 0.45, 0.2};
};
GroundDraw DrawGround(Rng& rng);

// The horizontal field of view that shows a kReferenceHeight_m person `person_height_px` tall at
// `range_m` in an image `width_px` wide, clamped to [0.6, 119] deg.
double HfovForPersonHeight_deg(double person_height_px, double range_m, int width_px);

// --- Whole scenes for the tracklet dataset ---------------------------------------------------

struct TrackletSceneOptions {
  std::string name;           // the scenario's name (the sequence's)
  std::string assets_dir;     // absolute folder of the meshes
  int frames = 150;
  int width_px = 640, height_px = 480;
  // Extra coverage, drawn after everything else (so 0 leaves a scene byte for byte as before):
  // with probability road_fraction a road crossing the area with 1-3 vehicles at 15-30 m/s
  // driving it end to end and back (they cross the view and leave it); with probability
  // hill_fraction hilly ground (a height field); with probability small_fraction a wide view:
  // the field of view (and every zoom keyframe) widened so that people are 5-12 px tall
  // (log-uniform), the clutter shrunk alike and the detector's half-area drawn in [20, 80] px^2,
  // so few-pixel people are detected now and then (what a high, wide camera delivers). Each in
  // [0, 1].
  double road_fraction = 0;
  double hill_fraction = 0;
  double small_fraction = 0;
};

// What DrawTrackletScene drew, beside the scenario itself (manifest.json records it).
struct TrackletSceneDraw {
  double frame_rate_hz = 0;
  int entities = 0, vehicles = 0, groups = 0, followers = 0, crossing_pairs = 0;
  int lookalikes = 0, late_starts = 0, early_ends = 0, occluders = 0;
  double area_radius_m = 0;        // the entities' paths stay within this of the centre
  double person_height_px = 0;     // a 1.75 m person's box height at the base zoom and range
  double slant_range_m = 0, elevation_deg = 0;
  scenario::FlightPattern flight = scenario::FlightPattern::kOrbit;
  scenario::GimbalMode gimbal = scenario::GimbalMode::kStare;
  int gimbal_slews = 0;            // scripted: keyframe moves
  std::string zoom = "constant";   // constant, smooth or stepped
  double zoom_ratio = 1;           // widest / narrowest field of view
  int detection_gaps = 0;
  bool motion_blur = false, sensor_noise = false, illumination_change = false;
  int road_vehicles = 0;           // the road's fast vehicles (road_fraction)
  double hill_amplitude_m = 0;     // 0: flat ground (hill_fraction)
  bool small_view = false;         // widened (small_fraction); person_height_px is then the new one
};

struct TrackletScene {
  scenario::Scenario scenario;     // not yet validated (sim::pipeline::ApplyOverrides does it)
  TrackletSceneDraw draw;
};

// One randomized scene (docs/tracklets.md "The randomizer"): frame rate {2, 5, 10} Hz; a flat
// textured ground; 1-20 entities (walkers, runners, some vehicles) on waypoint paths with turns
// and pauses inside an area sized to the view, some in groups (follow), some pairs timed to cross,
// some appearing late or leaving early, maybe a look-alike; 0-4 occluders beside the paths; an
// orbit, racetrack or waypoint flight; a stare, follow or scripted (orbit only, with slews)
// gimbal; constant, smooth or stepped zoom (ratio up to ~3); detector pd and clutter; detection
// gaps, blur, noise and illumination events. The first draw is the scenario's simulator seed.
TrackletScene DrawTrackletScene(Rng& rng, const TrackletSceneOptions& options);

}  // namespace skytrack::learn
