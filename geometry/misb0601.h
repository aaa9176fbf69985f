#pragma once
// MISB ST 0601 (UAS Datalink Local Set) KLV packets <-> FrameMetadata rows.
//
// Packet: the 16-byte Universal Key 06 0E 2B 34 02 0B 01 01 0E 01 03 01 01 00 00 00, a BER length
// (short form < 128, else 0x80 | n followed by n big-endian bytes), then local-set items, each a
// BER-OID tag, a BER length and a big-endian value. Mappings are those of ST 0601.17 (the legacy
// items used here have not changed since ST 0601.8); tag 65 (UAS LS Version Number) is written 17.
//
// Items written by EncodePacket, in this order (tag 2 first, ascending, checksum last):
//   tag  FrameMetadata field              wire            range          error value
//    2   precision_time_stamp_us          uint64 us       -              -
//    5   platform_heading_deg             uint16          0..360         - (wrapped to [0, 360))
//    6   platform_pitch_deg               int16           +-20           0x8000
//    7   platform_roll_deg                int16           +-50           0x8000
//   13   sensor_latitude_deg              int32           +-90           0x80000000
//   14   sensor_longitude_deg             int32           +-180          0x80000000
//   15   sensor_true_altitude_m           uint16          -900..19000 m  - (omitted)
//   16   sensor_hfov_deg                  uint16          0..180         - (omitted)
//   17   sensor_vfov_deg                  uint16          0..180         - (omitted)
//   18   sensor_relative_azimuth_deg      uint32          0..360         - (wrapped to [0, 360))
//   19   sensor_relative_elevation_deg    int32           +-180          0x80000000 (NaN only;
//                                                                        wrapped to (-180, 180])
//   20   sensor_relative_roll_deg         uint32          0..360         - (wrapped to [0, 360))
//   21   slant_range_m                    uint32          0..5e6 m       - (omitted)
//   23   frame_center_latitude_deg        int32           +-90           0x80000000
//   24   frame_center_longitude_deg       int32           +-180          0x80000000
//   25   frame_center_elevation_m         uint16          -900..19000 m  - (omitted)
//   65   (version)                        uint8           17             -
//   75   sensor_true_altitude_m           uint16          -900..19000 m  - (omitted)
//   78   frame_center_elevation_m         uint16          -900..19000 m  - (omitted)
//   90   platform_pitch_deg               int32           +-90           0x80000000
//   91   platform_roll_deg                int32           +-90           0x80000000
//    1   checksum                         uint16          -              -
// Mappings (ST 0601 "Map ... to ..."), rounded to the nearest integer:
//   signed n-bit over +-R:     int = round(v * (2^(n-1) - 1) / R),   v = int * R / (2^(n-1) - 1)
//   unsigned n-bit over a..b:  int = round((v - a) * (2^n - 1) / (b - a)), v = a + int (b - a) / (2^n - 1)
// so one step is 2R / (2^n - 2) (signed) or (b - a) / (2^n - 1) (unsigned). A signed item whose
// value is NaN or outside its range holds its error value (-2^(n-1), ST 0601's "out of range"
// indicator); an unsigned item has no error value in ST 0601, so a NaN or out-of-range value
// leaves it out of the packet (FrameMetadata's NaN frame centre and slant range: tags 23/24 hold
// 0x80000000, tags 21, 25 and 78 are absent). Circular angles are wrapped first, never rejected.
//
// Pitch and roll: tags 6/7 and the full-range tags 90/91 are ALWAYS both written (tag 6/7 hold
// 0x8000 when the angle is outside +-20 / +-50, tags 90/91 hold 0x80000000 outside +-90); the
// decoder prefers 90/91 (42 nano-degree steps) over 6/7.
// Altitudes: FrameMetadata's altitudes are WGS-84 ellipsoid heights (core/types.h), which is what
// tags 75 (Sensor Ellipsoid Height) and 78 (Frame Center Height Above Ellipsoid) mean. Tags 15
// (Sensor True Altitude) and 25 (Frame Center Elevation) are defined above mean sea level; this
// project has no geoid model, so they carry the same ellipsoid heights (off by the geoid
// undulation, |N| < ~110 m) for readers that know only those tags. The decoder prefers 75 / 78.
//
// Checksum (tag 1, last item, 2 bytes): the running 16-bit sum over every byte from the first byte
// of the key up to and including the checksum's tag and length bytes, the even-indexed bytes
// (0, 2, ...) added as the high byte: bcc += byte[i] << (8 * ((i + 1) % 2)).
//
// Decoding never throws on bad data and never reads outside the buffer: each packet gets a status
// and a message. Reference: MISB ST 0601.17 (items, mappings, checksum); MISB ST 0902.8 Annex C
// Tables 10 and 11 (the example packets in tests/geometry/misb0601_test.cc); SMPTE ST 336 (KLV).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"

namespace skytrack::geometry::misb0601 {

// The UAS Datalink Local Set's 16-byte Universal Key.
inline constexpr std::string_view kUasLocalSetKey{
    "\x06\x0E\x2B\x34\x02\x0B\x01\x01\x0E\x01\x03\x01\x01\x00\x00\x00", 16};
// The UAS LS version written in tag 65 (ST 0601.17).
inline constexpr int kVersion = 17;

// ST 0601 tag numbers used here.
enum Tag : uint32_t {
  kChecksum = 1,
  kPrecisionTimeStamp = 2,
  kPlatformHeading = 5,
  kPlatformPitch = 6,
  kPlatformRoll = 7,
  kSensorLatitude = 13,
  kSensorLongitude = 14,
  kSensorTrueAltitude = 15,
  kSensorHfov = 16,
  kSensorVfov = 17,
  kSensorRelativeAzimuth = 18,
  kSensorRelativeElevation = 19,
  kSensorRelativeRoll = 20,
  kSlantRange = 21,
  kFrameCenterLatitude = 23,
  kFrameCenterLongitude = 24,
  kFrameCenterElevation = 25,
  kVersionNumber = 65,
  kSensorEllipsoidHeight = 75,
  kFrameCenterHae = 78,
  kPlatformPitchFull = 90,
  kPlatformRollFull = 91,
};

// One UAS Datalink LS packet for a metadata row (the layout and the rules above); `frame` is not
// part of ST 0601 and is not written. Throws std::invalid_argument when precision_time_stamp_us
// is negative (tag 2 is mandatory and unsigned).
std::string EncodePacket(const FrameMetadata& md);

// The ST 0601 checksum of `bytes` (the algorithm above): for a packet, pass every byte but the
// last two (the checksum's value).
uint16_t Checksum(std::string_view bytes);

enum class PacketStatus {
  kOk,
  kNotUasLocalSet,   // does not start with kUasLocalSetKey (also: bytes skipped between packets)
  kBadLength,        // the packet's BER length is malformed (indefinite form, > 8 length bytes)
  kTruncated,        // the packet's BER length runs past the end of the buffer
  kMissingChecksum,  // the last item is not a 2-byte checksum (tag 1)
  kBadChecksum,      // the checksum does not match the bytes
  kBadItem,          // an item's tag or length is malformed or runs into the checksum
};
// "ok", "not a UAS Datalink LS packet", "bad BER length", "truncated", "missing checksum",
// "bad checksum", "bad item".
const char* ToString(PacketStatus status);

// One decoded packet (or, from DecodeStream, one run of bytes that could not be decoded).
struct DecodedPacket {
  PacketStatus status = PacketStatus::kNotUasLocalSet;
  std::string error;  // what was wrong, with byte offsets; empty when status is kOk
  size_t offset = 0;  // first byte in the buffer given to DecodePacket / DecodeStream
  size_t size = 0;    // bytes the packet (key + length + value) or the skipped run occupies;
                      // DecodePacket: the whole buffer when the packet could not be delimited
  // The decoded values when status is kOk: a field is NaN when its tags are absent, hold the
  // error value or have the wrong length; precision_time_stamp_us is 0 without a valid tag 2;
  // frame is 0. Pitch from tag 90 else 6, roll from 91 else 7, sensor altitude from 75 else 15,
  // frame centre elevation from 78 else 25. Headings and azimuths in [0, 360), the relative
  // roll in (-180, 180] (geometry/README.md), the relative elevation in [-180, 180].
  // All fields NaN (time 0) when status is not kOk: nothing of a corrupt packet is trusted.
  FrameMetadata metadata;
  int version = -1;                     // tag 65; -1 when absent
  std::vector<uint32_t> tags;           // every item's tag in packet order, checksum included
  std::vector<uint32_t> unknown_tags;   // items this decoder does not interpret (skipped)
  std::vector<uint32_t> invalid_tags;   // known items holding the error value or a value of the
                                        // wrong length (their fields are NaN unless another tag
                                        // gives them)

  bool ok() const { return status == PacketStatus::kOk; }
  bool Has(uint32_t tag) const;  // the packet has an item with this tag
};

// Decodes the packet at the start of `bytes` (the key, its BER length, the items, the checksum);
// bytes after the packet's length are not looked at (`size` says where it ended). Items with
// unknown tags are skipped; a known item of the wrong length is listed in invalid_tags.
DecodedPacket DecodePacket(std::string_view bytes);

// Where one packet lies in a stream.
struct PacketSlice {
  size_t offset = 0;       // first byte (of the key, or of the skipped run) in the stream
  std::string_view bytes;  // the packet: key + BER length + value (or the skipped run)
  PacketStatus status = PacketStatus::kOk;  // kOk, or why `bytes` is not a whole packet
                                            // (kNotUasLocalSet, kBadLength, kTruncated)
};

// Splits a stream of concatenated packets by key and BER length. Bytes that do not start with the
// key are returned as one kNotUasLocalSet slice up to the next key; a packet whose BER length is
// malformed or runs past the end is returned as a kBadLength / kTruncated slice from its key to
// the next key (or the end of the stream). The slices cover the stream exactly, in order; the
// checksum is not checked here.
std::vector<PacketSlice> SplitPackets(std::string_view stream);

// Splits `stream` (SplitPackets) and decodes each packet (DecodePacket), with offsets relative to
// `stream`. Every slice gives one entry, so corrupt packets and skipped bytes are reported in
// place; `*failed` (when given) is set to the number of entries that are not ok.
std::vector<DecodedPacket> DecodeStream(std::string_view stream, int* failed = nullptr);

}  // namespace skytrack::geometry::misb0601
