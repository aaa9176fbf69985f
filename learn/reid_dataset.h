#pragma once
// The simulated re-identification dataset (`skytrack dataset reid`): randomized people and
// vehicles, each rendered by several "cameras" (scenes that differ in platform position,
// elevation, range, zoom, lighting, blur and noise), cut with the tracker's own chip cutter
// (tracker::CutChipPixels, 100x100) and written in the Market-1501 layout (learn/market.h).
//
// How it is made (all draws from one std::mt19937_64 seeded by `seed`, explicit algorithms of
// sim/pipeline/random.h, so the same options give byte-identical files):
//   1. Identities 1..N: kind (walker, runner, car, truck), appearance (`looks` rich: clothing
//      colours from a palette of neutrals and hues, sleeves, backpack, hair, shoes, skin, hat,
//      height, build, paint; basic: the first datasets' colours, skin, hat, height, build, paint;
//      learn::LookStyle). Look-alike pairs: the second of a pair copies the first's appearance
//      with each colour channel, the height and the build moved by at most 0.04.
//   2. Split: units (a single identity or a look-alike pair) alternate between train and test
//      in a shuffled order, so both splits hold look-alikes and no identity is in both.
//   3. Scenes: the units of a split, shuffled, fill groups of about `group_size` identities that
//      wander (looping waypoints) within a few metres of the field centre; a look-alike pair is
//      always in the same group. Each group is rendered by `cameras` cameras (camera c = Market
//      camera c, sequence 1): an orbit around the centre at a drawn slant range and elevation,
//      a field of view chosen so that a 1.75 m person is a drawn 10-60 px tall, drawn sun,
//      ambient light, tint, motion blur and sensor noise.
//   4. Chips: the frames are JPEG-encoded at the simulator's quality (what the tracker reads),
//      every truth box with visibility >= 0.6, inside the image and at least 6 px tall is cut;
//      per identity and camera `chips_per_camera` of them are kept, evenly spread in time.
//      Test identities seen by fewer than 2 cameras are dropped (counted); per test identity and
//      camera with at least 2 chips the middle chip is the query, the others are the gallery
//      (so every query has its identity in the gallery of another camera).
//   4b. DIR/frame_colour.csv: each chip's frame's mean colour (tracker::FrameMeanBgr of the
//      JPEG frame it was cut from), the reference of the frame-grey-world input (learn/market.h).
//   5. DIR/manifest.json records every option, every identity and every camera drawn, and the
//      look-alike identities (what `skytrack eval-reid` scores as the look-alike subset).
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace skytrack::learn {

struct ReidDatasetOptions {
  std::string out_dir;          // required
  std::string assets_dir;       // the scenes/ folder with the meshes, required
  int identities = 200;         // [4, 9999]
  uint64_t seed = 1;
  int cameras = 3;              // cameras per scene, [2, 9] (Market-1501 camera digits)
  int group_size = 5;           // identities per scene, [1, 20]
  int frames = 24;              // frames per camera (1 Hz), [2, 1000]
  int chips_per_camera = 6;     // chips kept per identity and camera, [2, 100]
  int width_px = 640;           // rendered frame size, [64, 4096]
  int height_px = 480;
  double lookalike_fraction = 0.2;  // share of identities in look-alike pairs, [0, 1]
  double vehicle_fraction = 0.2;    // share of vehicles (cars and trucks), [0, 1]
  std::string looks = "rich";       // "rich" or "basic" (learn::LookStyle)
  // How each camera's person height and light are drawn. "scenarios" (the default): the height a
  // 1.75 m person is drawn at comes from the distribution of the person boxes of the shipped and
  // edge scenarios' ground truth (kScenarioPersonHeightQuantiles, learn/README.md), and a quarter
  // of the cameras add a global light change and colour cast like the edge suite's illumination
  // events. "log-uniform": 10-60 px log-uniformly, no extra cast (the datasets before issue 25;
  // their bytes are reproduced).
  std::string camera_draw = "scenarios";
  // "apart" (the default): the two members of a look-alike pair are in different scene groups,
  // so a query's twin is never under the query's own camera. "same-scene": in the same group
  // (the datasets before issue 25).
  std::string lookalikes = "apart";

  // Checks every field; on failure writes "FIELD: VALUE: RULE" to *error.
  bool IsValid(std::string* error) const;
};

// The inverse CDF of the person box heights the tracker sees (pixels), as (quantile, height)
// knots interpolated linearly: the shipped and edge scenarios' ground truth, smoothed
// (learn/README.md, "The sizes and light the tracker sees").
const std::vector<std::pair<double, double>>& ScenarioPersonHeightQuantiles();
double PersonHeightAtQuantile_px(double u);  // u in [0, 1]

struct ReidDatasetSummary {
  int train_identities = 0, test_identities = 0;
  int dropped_test_identities = 0;  // seen by fewer than 2 cameras
  int train_chips = 0, gallery_chips = 0, query_chips = 0;
  int sequences = 0;
  double chip_height_min_px = 0, chip_height_max_px = 0;  // people's source boxes
};

// The small fixed dataset on which `skytrack train reid` records a model card's "check" figures
// and a test re-scores the shipped models: 40 identities, seed 4242, 3 cameras, the cameras and
// look-alikes drawn as before issue 25 (log-uniform, same-scene), the defaults otherwise (about
// 10 s to render).
ReidDatasetOptions CheckDatasetOptions(const std::string& out_dir, const std::string& assets_dir);

// Writes the dataset (the three split folders are emptied of images first). Throws InputError
// for invalid options or an unwritable folder. progress(done, total) after each sequence.
ReidDatasetSummary GenerateReidDataset(const ReidDatasetOptions& options,
                                       const std::function<void(int, int)>& progress = {});

}  // namespace skytrack::learn
