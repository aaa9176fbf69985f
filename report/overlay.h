#pragma once
// The overlay player's frames: for a subsample of a sequence's frames, one JPEG holding a tile
// for the truth and a tile per configuration, each box drawn in its id's colour and labelled with
// the id, the frame number on every tile and the events active in that frame on the truth tile.
// The frame images of the sequence (seqinfo.ini's imDir) are the background; a sequence without
// them (--no-images, a sweep sample) gets a plain grey background of the image size.
#include <string>
#include <vector>

#include "core/types.h"

namespace skytrack::report {

struct OverlayOptions {
  int max_frames = 120;       // at most this many frames (every k-th, k = ceil(length / max))
  int tile_width_px = 480;    // each tile is scaled to this width (never up)
  int jpeg_quality = 70;      // [1, 100]
  int columns = 2;            // tiles per row of the frame image
};
// Empty when the options are valid, else the reason naming the field.
std::string CheckOverlayOptions(const OverlayOptions& options);

struct OverlayTracks {
  std::string name;           // the configuration
  std::vector<TrackBox> rows;
};

struct OverlayFrame {
  int frame = 0;                         // 1-based sequence frame
  std::string jpeg;                      // the encoded image (raw bytes)
  std::vector<std::string> active_events;  // "kind first-last [entities] params" of each event
};

// The text of one event for the player: "detection_gap 20-27 entities 1 (gap_frames=8)".
std::string DescribeEvent(const EventRecord& event);

// The colour of an id, BGR in [0, 255]: a golden-ratio walk round the hue circle, so that
// neighbouring ids differ. The same id always has the same colour.
void IdColourBgr(int id, int* b, int* g, int* r);

// Renders the frames. `sequence_dir` holds seqinfo.ini (read for the length, size and imDir);
// an image that is missing or cannot be decoded falls back to the grey background for that
// frame. Throws InputError for a bad seqinfo.ini (core/mot_io.h).
std::vector<OverlayFrame> RenderOverlay(const std::string& sequence_dir,
                                        const std::vector<GroundTruthBox>& truth,
                                        const std::vector<OverlayTracks>& tracks,
                                        const std::vector<EventRecord>& events,
                                        const OverlayOptions& options);

}  // namespace skytrack::report
