#pragma once
// A re-identification test set cut from MOTChallenge sequences (`skytrack dataset reid-from-sequences`):
// what the tracker would see of the targets of a user's own scenarios, scored by `skytrack
// eval-reid` like the simulated dataset.
//
// Each sequence is split in time into `cameras` equal parts; each part is a camera (Market
// camera c = part c). Every truth box of a person (class 1; with `vehicles` also the other
// classes) that is considered, visible >= min_visibility, at least min_height_px tall and inside
// the image (1 px margin) is a candidate; per identity and part `chips_per_camera` of them are
// kept, evenly spread in time, cut from the frame with the tracker's cutter (CutChipPixels).
// Identities seen in fewer than 2 parts are dropped. Per identity and part with >= 2 chips the
// middle chip is the query, the others go to the gallery (the simulated dataset's protocol);
// every identity is a test identity (bounding_box_train/ stays empty). Identity numbers run
// over the sequences in the order given (sequence 1's truth ids first).
// Written beside the layout: frame_colour.csv (each chip's frame mean colour, learn/market.h) and
// manifest.json ("skytrack-reid-sequences-1": the options, the sources, per identity its
// sequence and truth id, per (sequence, part) the median person box height as
// person_height_px, which eval-reid's size bands read).
#include <string>
#include <vector>

namespace skytrack::learn {

struct SequenceChipsOptions {
  std::vector<std::string> sequences;  // MOTChallenge sequence folders with gt/gt.txt and images
  std::string out_dir;
  int cameras = 3;               // parts per sequence, [2, 9]
  int chips_per_camera = 6;      // [2, 100]
  double min_height_px = 14;     // [2, 10000]
  double min_visibility = 0.6;   // [0, 1]
  bool vehicles = false;         // also the other classes
  bool IsValid(std::string* error) const;
};

struct SequenceChipsSummary {
  int identities = 0, dropped_identities = 0, query_chips = 0, gallery_chips = 0;
};

// Throws InputError for bad options, a sequence without gt/gt.txt or an unreadable frame.
SequenceChipsSummary CutSequenceChips(const SequenceChipsOptions& options);

}  // namespace skytrack::learn
