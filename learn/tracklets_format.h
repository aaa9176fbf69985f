#pragma once
// The tracklet dataset on disk (`skytrack dataset tracklets`, docs/tracklets.md): what the writer
// (tracklets_dataset.h) writes and the reader (tracklets_io.h) reads. No torch here.
//
// DIR/manifest.json             format "skytrack-tracklets-1", every option, per sequence its
//                               name, seed, split and what the randomizer drew
// DIR/SEQ/                      a MOTChallenge sequence as `skytrack simulate` writes it
//                               (seqinfo.ini, gt/gt.txt, det/det.txt, metadata.csv,
//                               events.csv, scenario.resolved.yaml; img1/ only with --images)
// DIR/SEQ/tracklets.csv         per entity and frame in gt, what the model reads:
//   frame,id,class,visibility,truth_x,truth_y,truth_w,truth_h,det_index,det_x,det_y,det_w,det_h,det_score
//   det_index: 0-based position of the entity's detection among the frame's det.txt rows (file
//   order), -1 when the detector missed it (det_* empty then). Frame order, then id order.
// DIR/SEQ/chips/FFFFFF.png      the frame's detection chips (tracker::CutChipPixels of each
//                               det.txt row of the frame, in file order) side by side:
//                               (100 * n) x 100, BGR (8-bit PNG); absent when the frame has
//                               no detection
// DIR/SEQ/context/FFFFFF.png    the same for the context crops (tracker::CutContextPixels),
//                               (64 * n) x 64
// Chips and context crops are cut from the frame as the tracker reads it (the simulator's JPEG,
// decoded), so the model trains on exactly what `skytrack track` hands it. Metadata of a row is
// metadata.csv's row of its frame.
#include <cstdio>
#include <string>

namespace skytrack::learn {

// manifest.json's "format".
inline constexpr const char* kTrackletFormat = "skytrack-tracklets-1";
// tracklets.csv's header row.
inline constexpr const char* kTrackletsCsvHeader =
    "frame,id,class,visibility,truth_x,truth_y,truth_w,truth_h,det_index,det_x,det_y,det_w,det_h,"
    "det_score";

// A frame's file in chips/ and context/: 6 digits and `ext` ("000007.png").
inline std::string TrackletFrameFile(int frame, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d%s", frame, ext);
  return name;
}

enum class Split { kTrain, kValidation, kTest };
// "train", "validation", "test" (the manifest's and plan.json's "split").
inline const char* ToString(Split split) {
  switch (split) {
    case Split::kTrain: return "train";
    case Split::kValidation: return "validation";
    case Split::kTest: return "test";
  }
  return "?";
}

}  // namespace skytrack::learn
