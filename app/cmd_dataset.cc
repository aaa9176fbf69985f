// skytrack dataset reid: the simulated re-identification dataset in the Market-1501 layout.
// skytrack dataset tracklets: the DeepEKF training sequences (docs/tracklets.md).
#include <cstdio>
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "core/progress.h"
#include "learn/reid_dataset.h"
#include "learn/tracklets.h"

#ifndef SKYTRACK_SCENES_DIR
#define SKYTRACK_SCENES_DIR "scenes"
#endif

namespace skytrack::app {

void AddDatasetCommand(CLI::App& app) {
  CLI::App* dataset = app.add_subcommand("dataset", "Generate training data for learned comparators");
  dataset->require_subcommand(1);
  auto o = std::make_shared<learn::ReidDatasetOptions>();
  o->assets_dir = SKYTRACK_SCENES_DIR;
  CLI::App* reid = dataset->add_subcommand(
      "reid",
      "Render randomized people and vehicles seen by several cameras, cut their truth boxes with "
      "the tracker's chip cutter (100x100) and write the Market-1501 layout (bounding_box_train/, "
      "bounding_box_test/, query/, PPPP_cCsS_FFFFFF_DD.jpg) and manifest.json. The same options "
      "give identical files.");
  reid->add_option("--out", o->out_dir, "dataset folder (created if needed)")->required();
  reid->add_option("--identities", o->identities, "number of identities, train + test")
      ->capture_default_str();
  reid->add_option("--seed", o->seed, "random seed")->capture_default_str();
  reid->add_option("--cameras", o->cameras, "cameras per scene (2-9)")->capture_default_str();
  reid->add_option("--group-size", o->group_size, "identities per scene")->capture_default_str();
  reid->add_option("--frames", o->frames, "frames per camera (1 Hz)")->capture_default_str();
  reid->add_option("--chips-per-camera", o->chips_per_camera,
                   "chips kept per identity and camera")->capture_default_str();
  reid->add_option("--width", o->width_px, "rendered frame width")->capture_default_str();
  reid->add_option("--height", o->height_px, "rendered frame height")->capture_default_str();
  reid->add_option("--lookalike-fraction", o->lookalike_fraction,
                   "share of identities in look-alike pairs (near-identical clothing)")
      ->capture_default_str();
  reid->add_option("--vehicle-fraction", o->vehicle_fraction, "share of cars and trucks")
      ->capture_default_str();
  reid->add_option("--assets", o->assets_dir, "folder of the meshes")->capture_default_str();
  auto quiet = std::make_shared<bool>(false);
  reid->add_flag("--quiet", *quiet, "No progress on stderr (default: a bar on a terminal, a line "
                                    "per tenth otherwise)");
  reid->callback([o, quiet] {
    Progress bar("dataset", "sequences", ProgressStyleFor(*quiet));
    const learn::ReidDatasetSummary s =
        learn::GenerateReidDataset(*o, [&bar](int k, int n) { bar.Update(k, n); });
    std::cout << "wrote " << o->out_dir << ": " << s.train_identities << " train identities ("
              << s.train_chips << " chips), " << s.test_identities << " test identities ("
              << s.query_chips << " query, " << s.gallery_chips << " gallery chips), "
              << s.dropped_test_identities << " test identities dropped (< 2 cameras), "
              << s.sequences << " sequences, people " << s.chip_height_min_px << "-"
              << s.chip_height_max_px << " px tall\n";
  });

  auto t = std::make_shared<learn::TrackletDatasetOptions>();
  t->assets_dir = SKYTRACK_SCENES_DIR;
  CLI::App* tracklets = dataset->add_subcommand(
      "tracklets",
      "Simulate randomized scenes (1-20 entities with turns, stops, groups and crossings; orbit, "
      "racetrack and waypoint flights; stare, follow and scripted gimbals; zoom; detection gaps, "
      "blur, noise, illumination) and write each as a MOTChallenge sequence plus tracklets.csv "
      "(per entity and frame: truth box, linked detection), chips/ (100x100) and context/ (64x64) "
      "of every detection, and manifest.json with the train / validation / test split by "
      "sequence (docs/tracklets.md). The same options give identical files.");
  tracklets->add_option("--out", t->out_dir, "dataset folder (created if needed)")->required();
  tracklets->add_option("--sequences", t->sequences, "number of sequences (3-10000)")
      ->capture_default_str();
  tracklets->add_option("--seed", t->seed, "random seed")->capture_default_str();
  tracklets->add_option("--frames", t->frames, "frames per sequence (16-5000)")->capture_default_str();
  tracklets->add_option("--width", t->width_px, "rendered frame width")->capture_default_str();
  tracklets->add_option("--height", t->height_px, "rendered frame height")->capture_default_str();
  tracklets->add_flag("--images", t->write_images, "also keep each sequence's frames in img1/");
  tracklets->add_option("--validation-fraction", t->validation_fraction,
                        "share of the sequences in the validation split (0-0.5)")
      ->capture_default_str();
  tracklets->add_option("--test-fraction", t->test_fraction,
                        "share of the sequences in the test split (0.05-0.5)")
      ->capture_default_str();
  tracklets->add_option("--assets", t->assets_dir, "folder of the meshes")->capture_default_str();
  auto tquiet = std::make_shared<bool>(false);
  tracklets->add_flag("--quiet", *tquiet, "No progress on stderr (default: a bar on a terminal, a "
                                          "line per tenth otherwise)");
  tracklets->callback([t, tquiet] {
    Progress bar("dataset", "sequences", ProgressStyleFor(*tquiet));
    const learn::TrackletDatasetSummary s =
        learn::GenerateTrackletDataset(*t, [&bar](int k, int n) { bar.Update(k, n); });
    std::cout << "wrote " << t->out_dir << ": " << s.sequences << " sequences ("
              << s.train_sequences << " train, " << s.validation_sequences << " validation, "
              << s.test_sequences << " test), " << s.entity_frames << " entity-frames ("
              << s.detected_entity_frames << " detected), " << s.detections << " detections\n";
  });
}

}  // namespace skytrack::app
