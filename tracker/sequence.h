#pragma once
// Reading a MOTChallenge-layout sequence directory (docs/sequence.md) into per-frame tracker input:
//   SEQ/seqinfo.ini     required: frameRate, seqLength, imWidth > 0, imHeight > 0
//   SEQ/det/det.txt     required (may be empty): frame,-1,x,y,w,h,score[,class,...]
//   SEQ/metadata.csv    optional: when present, exactly one row per frame 1..seqLength
//   SEQ/<imDir>/NNNNNN<imExt>   optional: when the folder exists, every frame's image must too
//                       (a file where the folder belongs is an error, and so is a folder,
//                       a named FIFO or a device in a frame image's place). A frame image that
//                       cannot be decoded, or a .jpg without its end-of-image marker (cut
//                       part-way), is not an error: the frame is tracked without chips, a
//                       one-line warning naming the file goes to stderr and
//                       frames_unreadable_image() counts it.
// Frames count from 1. Every frame 1..seqLength gives a FrameInput, with or without detections.
// Missing or malformed files throw InputError naming the file (and line where known).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/types.h"
#include "tracker/observation.h"

namespace skytrack::tracker {

// The chip the comparators see: `box` clamped to the image, cut, resized to kChipSizePx square
// with cv::INTER_AREA, converted to CV_32FC3 and normalised per channel to zero mean and unit
// variance (a channel with variance < 1e-12 becomes all zeros). Empty when the clamped box has no
// pixel. `image` is 8-bit, 1 or 3 channels (1 is replicated to 3).
cv::Mat CutChip(const cv::Mat& image, const BoundingBox& box);
// The two halves of CutChip, for code that stores chips (the re-identification dataset keeps the
// 8-bit pixels as JPEG and normalises when it reads them): CutChipPixels is the clamped, cut,
// resized CV_8UC3 chip (empty as CutChip); NormalizeChip turns it into what CutChip returns.
cv::Mat CutChipPixels(const cv::Mat& image, const BoundingBox& box);
cv::Mat NormalizeChip(const cv::Mat& chip_8u);
// Colour constancy by the frame (grey world): the frame's mean colour, per channel (B, G, R),
// over every pixel of the 8-bit image (1, 3 or 4 channels; a grey image gives three equal
// values); (0, 0, 0) for an empty image.
cv::Scalar FrameMeanBgr(const cv::Mat& image);
// The chip as if its frame had been lit by neutral light of the reference level: each channel
// times kGreyWorldLevel / frame_mean_bgr[c] (saturating to 8 bits), so a change of the frame's
// light or tint (sun, exposure gain, a colour cast: a factor per channel on every pixel) leaves
// the chip as it was. A reference channel under 1 (no frame: (0, 0, 0)) is replaced by the
// chip's own mean colour (grey world over the chip), so hand-made chips still map. `chip` is
// what CutChipPixels returns (CV_8UC3, std::invalid_argument otherwise).
inline constexpr double kGreyWorldLevel = 100;
cv::Mat BalanceChipToFrame(const cv::Mat& chip, const cv::Scalar& frame_mean_bgr);
// The context crop: a square of side max(kContextScale * max(w, h), kContextMinSide_px) pixels
// centred on the box centre, the part outside the image filled by replicating the border,
// resized to kContextSizePx square with cv::INTER_AREA, CV_8UC3 BGR. Empty when the box is not
// finite or its centre lies outside the image. What DeepEKF reads of a target's surroundings.
inline constexpr double kContextScale = 3.0;
inline constexpr double kContextMinSide_px = 32.0;
cv::Mat CutContextPixels(const cv::Mat& image, const BoundingBox& box);

// The detection's local background: a box of the same size beside `box`, 1.5 box widths to the
// right, else to the left, else 1.5 box heights below, else above: the first that lies wholly
// inside the width x height image and overlaps none of `frame_boxes` (the frame's detections,
// `box` among them). False when none does (a crowded frame, or a box as large as a third of the
// image). What the Siamese comparators embed as the frame's background (tracker/learned/siamese.h).
bool BackgroundBoxBeside(const BoundingBox& box, const std::vector<BoundingBox>& frame_boxes,
                         int width_px, int height_px, BoundingBox* background);

// The frame's observations from its detections (in order) and its image (BGR, 8-bit; empty:
// no chips), appended to in->observations with their index: what ReadFrame does with what it
// read, for a caller that has the frame in memory (the closed loop, experiment/closed_loop.h).
void AddObservations(const std::vector<Detection>& detections, const cv::Mat& image,
                     FrameInput* in);

class SequenceReader final {
 public:
  // Reads seqinfo.ini, det/det.txt and metadata.csv (images are read frame by frame).
  explicit SequenceReader(std::string sequence_dir);

  const std::string& dir() const { return dir_; }
  const SequenceInfo& info() const { return info_; }
  int num_frames() const { return info_.length_frames; }
  bool has_metadata() const { return !metadata_.empty(); }
  bool has_images() const { return has_images_; }
  // metadata()[f - 1] is frame f's row; empty without metadata.csv.
  const std::vector<FrameMetadata>& metadata() const { return metadata_; }
  // All detections, in file order.
  const std::vector<Detection>& detections() const { return detections_; }
  std::string ImagePath(int frame) const;
  // The first row with metadata (a frame without metadata skipped, core/mot_io.h
  // IsFrameWithoutMetadata); null when there is none. What anchors the geo EKF's local frame.
  const FrameMetadata* first_metadata() const;

  // The frame's input, frame in [1, num_frames()]. Reads and cuts the frame image when the
  // sequence has images. FrameContext::metadata points into this reader (valid while it lives).
  FrameInput ReadFrame(int frame) const;
  // Frames whose image could not be read so far (each read once per ReadFrame call).
  int frames_unreadable_image() const { return frames_unreadable_image_; }

 private:
  std::string dir_;
  SequenceInfo info_;
  std::vector<Detection> detections_;
  std::vector<std::vector<int>> detections_by_frame_;  // indices into detections_, per frame - 1
  std::vector<FrameMetadata> metadata_;
  bool has_images_ = false;
  mutable int frames_unreadable_image_ = 0;

  cv::Mat ReadImage(int frame) const;  // empty (and counted) when unreadable
};

}  // namespace skytrack::tracker
