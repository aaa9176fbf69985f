#pragma once
// The Market-1501 folder layout (Zheng et al. 2015), read and written by name only, so any
// re-identification tool reads what `skytrack dataset reid` writes and `skytrack eval-reid` scores
// the real Market-1501 unchanged:
//   DIR/bounding_box_train/   training identities
//   DIR/bounding_box_test/    gallery of the test identities (plus distractors 0000, junk -1)
//   DIR/query/                queries of the test identities
// File names PPPP_cCsS_FFFFFF_DD.jpg: identity (4 digits, or -1), camera C and sequence S (one
// digit each in Market-1501; any count of digits is read), frame, box index in the frame.
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace skytrack::learn {

inline constexpr const char* kTrainDir = "bounding_box_train";
inline constexpr const char* kGalleryDir = "bounding_box_test";
inline constexpr const char* kQueryDir = "query";
// Beside the layout (other tools ignore it): masks/NAME.png, the person's or vehicle's pixels of
// each training chip (8-bit, 255 = the target, cut and resized as the chip), from the
// simulator's id pass; training uses them to swap the background (learn/train.h).
inline constexpr const char* kMaskDir = "masks";

// Beside the layout: DIR/frame_colour.csv, header "file,b,g,r", one row per image of any split
// (its file name, unique across the splits): the mean colour of the frame the chip was cut from
// (tracker::FrameMeanBgr), the reference of the frame-grey-world input. Absent for folders not
// made by `skytrack dataset reid` (the real Market-1501).
inline constexpr const char* kFrameColourFile = "frame_colour.csv";

struct MarketName {
  int identity = 0;   // -1 junk, 0 distractor
  int camera = 1;     // >= 1
  int sequence = 1;   // >= 1
  int frame = 0;      // >= 0
  int box = 0;        // >= 0
};

// "0007_c2s1_000123_01.jpg" from {7, 2, 1, 123, 1}.
std::string FormatMarketName(const MarketName& n);
// Parses a file name (not a path); false when it is not in the layout.
bool ParseMarketName(const std::string& file_name, MarketName* out);

struct MarketImage {
  std::string path;
  MarketName name;
};

// The .jpg/.jpeg/.png files of DIR/SPLIT sorted by file name. Throws InputError naming the folder
// when it does not exist, and naming the file when a name is not in the layout.
std::vector<MarketImage> ReadMarketSplit(const std::string& dir, const std::string& split);

// k of n items (k <= n) evenly spread over them in order: indices round(i (n - 1) / (k - 1)), the
// middle one for k = 1. How both re-identification datasets keep a camera's chips in time.
std::vector<int> EvenlySpread(int n, int k);
// Writes a chip as a JPEG file of the datasets' quality (95). Throws InputError naming the path.
inline constexpr int kChipJpegQuality = 95;
void WriteChipJpeg(const std::string& path, const cv::Mat& chip);

struct FrameColour {
  std::string file;   // file name, no folder
  cv::Scalar bgr;     // the frame's mean B, G, R
};
// Writes DIR/frame_colour.csv (rows sorted by file name). Throws InputError when unwritable.
void WriteFrameColours(const std::string& dir, std::vector<FrameColour> rows);
// file name -> frame colour; empty when DIR has no frame_colour.csv. A bad row is an InputError
// naming the file, line, field, value and rule (three finite values in [0, 255]; no duplicate).
std::map<std::string, cv::Scalar> ReadFrameColours(const std::string& dir);

}  // namespace skytrack::learn
