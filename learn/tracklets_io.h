#pragma once
// The reader of the tracklet dataset (laid out as tracklets_format.h says; docs/tracklets.md,
// "Loading"): the manifest and, per sequence, its boxes, metadata and detection links, read
// strictly. No torch here.
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/types.h"
#include "learn/tracklets_format.h"

namespace skytrack::learn {

// One det.txt row of a frame, linked to the entity it came from.
struct TrackletDetection {
  Detection detection;
  int entity = 0;               // gt id it came from, 0 for clutter
};

// One tracklets.csv row.
struct TrackletStep {
  int frame = 0;
  int id = 0;
  int class_id = 1;
  double visibility = 0;
  BoundingBox truth;
  int det_index = -1;           // into TrackletSequence::detections[frame - 1]
};

// One sequence of the dataset, read whole (boxes, metadata); chips and context crops are read
// per frame on demand.
class TrackletSequence {
 public:
  // Reads DIR/SEQ (seqinfo.ini, det.txt, metadata.csv, tracklets.csv). InputError naming the file,
  // line, field and rule on anything malformed (e.g. a det_index past the frame's detections).
  TrackletSequence(std::string dir, Split split);

  const std::string& dir() const { return dir_; }
  const std::string& name() const { return info_.name; }
  Split split() const { return split_; }
  const SequenceInfo& info() const { return info_; }
  int num_frames() const { return info_.length_frames; }
  // metadata()[f - 1]: frame f's row (every frame has one).
  const std::vector<FrameMetadata>& metadata() const { return metadata_; }
  // detections()[f - 1]: frame f's det.txt rows in file order, with their entity.
  const std::vector<std::vector<TrackletDetection>>& detections() const { return detections_; }
  // Entity ids present (ascending) and, per id, its steps in frame order.
  const std::vector<int>& entity_ids() const { return entity_ids_; }
  const std::vector<TrackletStep>& steps(int id) const;

  // The frame's chips / context crops, one per detection in detections()[frame - 1] order
  // (100x100 / 64x64 CV_8UC3 BGR). Empty vector for a frame without detections. InputError when
  // the PNG is missing or its size does not match the frame's detections.
  std::vector<cv::Mat> Chips(int frame) const;
  std::vector<cv::Mat> Contexts(int frame) const;

 private:
  std::string dir_;
  Split split_;
  SequenceInfo info_;
  std::vector<FrameMetadata> metadata_;
  std::vector<std::vector<TrackletDetection>> detections_;
  std::vector<int> entity_ids_;
  std::vector<std::vector<TrackletStep>> steps_;  // index = position in entity_ids_
};

// The dataset: manifest.json and every sequence of the requested splits.
class TrackletDataset {
 public:
  // InputError naming the file when DIR/manifest.json is missing or not this format.
  explicit TrackletDataset(const std::string& dir);
  const std::string& dir() const { return dir_; }
  // Names of the sequences of one split, manifest order.
  std::vector<std::string> SequenceNames(Split split) const;
  // Loads one split's sequences.
  std::vector<TrackletSequence> Load(Split split) const;
  // manifest.json, verbatim.
  const std::string& manifest_text() const { return manifest_; }

 private:
  std::string dir_;
  std::string manifest_;
  std::vector<std::pair<std::string, Split>> sequences_;
};

}  // namespace skytrack::learn
