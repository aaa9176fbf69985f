#pragma once
// STANAG 4609 in and out (docs/stanag4609.md): a sequence directory (docs/sequence.md) written as
// an MPEG-2 transport stream with H.264 video and a synchronous KLV metadata stream of MISB ST
// 0601 packets (geometry/misb0601.h), and such a file read back into a sequence directory.
// Through the FFmpeg libraries (libavformat's mpegts muxer and demuxer, libavcodec's libx264
// encoder and H.264 decoder); no muxer of our own.
#include <string>

namespace skytrack::media {

struct ExportOptions {
  int crf = 18;            // libx264 constant rate factor (0 lossless .. 51)
  std::string preset = "veryfast";
};

struct ExportSummary {
  int frames = 0;
  int klv_packets = 0;     // one per frame with a metadata row
  std::string video_codec, klv_codec;
};

// Writes SEQ (seqinfo.ini, img1/ frames, metadata.csv when present) as FILE (.ts): H.264 at the
// sequence's frame rate (yuv420p, one encoder thread, so the file repeats byte for byte), and
// per frame one ST 0601 packet with the frame's presentation time stamp in a synchronous KLV
// stream (stream_type 0x15, the metadata AU cell of ISO 13818-1; FFmpeg's FF_PROFILE_KLVA_SYNC).
// InputError for a sequence without images, an odd image size (yuv420p needs even sides), a
// missing or unreadable frame, or an output that cannot be written.
ExportSummary ExportSequence(const std::string& sequence_dir, const std::string& out_file,
                             const ExportOptions& options = {});

struct ImportSummary {
  int frames = 0;
  int klv_packets = 0;             // KLV packets read (decoded ones and corrupt ones)
  int klv_corrupt = 0;             // of them, not decoded (bad key, length, checksum: skipped)
  int frames_without_metadata = 0; // no packet within half a frame period of the frame
  double frame_rate_hz = 0;
};

// Reads FILE (a transport stream, or any container FFmpeg reads, e.g. MP4) into SEQ:
// img1/NNNNNN.jpg (every decoded video frame, in order), seqinfo.ini, and metadata.csv from the
// KLV: per frame the packet nearest in time (the file's KLV stream, or `klv_file`: raw
// concatenated ST 0601 packets, matched by their precision time stamps, the first packet's at the
// first frame). A frame with no packet within half a frame period gets a row of NaN (counted),
// which the tracker reads as a frame without metadata; without any packet there is no
// metadata.csv. No gt/. InputError naming the file for one FFmpeg cannot open or without video.
ImportSummary ImportFile(const std::string& in_file, const std::string& sequence_dir,
                         const std::string& klv_file = "");

}  // namespace skytrack::media
