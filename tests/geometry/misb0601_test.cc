#include "geometry/misb0601.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "geometry/attitude.h"

namespace skytrack::geometry::misb0601 {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// "06 0E 2B ..." -> bytes.
std::string Hex(const std::string& text) {
  std::istringstream in(text);
  std::string out, byte;
  while (in >> byte) out.push_back(static_cast<char>(std::stoul(byte, nullptr, 16)));
  return out;
}

// MISB ST 0902.8 Annex C, Table 10 ("Dynamic & Constant"): a complete ST 0601 packet (228 bytes,
// BER length 81 D2) with Mission ID "Mission 12", Platform Designation "Predator", Image Source
// Sensor "EO Nose", Image Coordinate System "Geodetic WGS84", a Security Local Set (tag 48),
// UAS LS version 6 and a MIIS Core Identifier (tag 94). Bytes as reproduced by the open-source KLV
// test suites that cite the table (the standard itself is not in the reference corpus); the
// checksum 3E 1E and the values below (ST 0601's own example values) check them independently.
const std::string kTable10 = Hex(
    "06 0E 2B 34 02 0B 01 01 0E 01 03 01 01 00 00 00 81 D2 02 08 00 04 60 50 58 4E 01 80 03 0A 4D 69 "
    "73 73 69 6F 6E 20 31 32 05 02 71 C2 06 02 FD 3D 07 02 08 B8 0A 08 50 72 65 64 61 74 6F 72 0B 07 "
    "45 4F 20 4E 6F 73 65 0C 0E 47 65 6F 64 65 74 69 63 20 57 47 53 38 34 0D 04 55 95 B6 6D 0E 04 5B "
    "53 60 C4 0F 02 C2 21 10 02 CD 9C 11 02 D9 17 12 04 72 4A 0A 20 13 04 87 F8 4B 86 14 04 7D C5 5E "
    "CE 15 04 03 83 09 26 16 02 12 81 17 04 F1 01 A2 29 18 04 14 BC 08 2B 19 02 34 F3 30 1C 01 01 01 "
    "02 01 07 03 05 2F 2F 55 53 41 0C 01 07 0D 06 00 55 00 53 00 41 16 02 00 0A 41 01 06 5E 22 01 70 "
    "F5 92 F0 23 73 36 4A F8 AA 91 62 C0 0F 2E B2 DA 16 B7 43 41 00 08 41 A0 BE 36 5B 5A B9 6A 36 45 "
    "01 02 3E 1E");
// MISB ST 0902.8 Annex C, Table 11 ("Dynamic Only"): the same dynamic items, short-form length 61.
const std::string kTable11 = Hex(
    "06 0E 2B 34 02 0B 01 01 0E 01 03 01 01 00 00 00 61 02 08 00 04 60 50 58 4E 01 80 05 02 71 C2 06 "
    "02 FD 3D 07 02 08 B8 0D 04 55 95 B6 6D 0E 04 5B 53 60 C4 0F 02 C2 21 10 02 CD 9C 11 02 D9 17 12 "
    "04 72 4A 0A 20 13 04 87 F8 4B 86 14 04 7D C5 5E CE 15 04 03 83 09 26 16 02 12 81 17 04 F1 01 A2 "
    "29 18 04 14 BC 08 2B 19 02 34 F3 41 01 06 01 02 5C 2B");

// The example values of MISB ST 0601 ("Example Value" of each item, the values the example
// packets were made from), and the packets' time stamp 2009-01-12T22:08:22Z.
FrameMetadata ExampleValues() {
  FrameMetadata md;
  md.precision_time_stamp_us = 1231798102000000;
  md.platform_heading_deg = 159.9744;
  md.platform_pitch_deg = -0.4315251;
  md.platform_roll_deg = 3.405814;
  md.sensor_latitude_deg = 60.1768229669783;
  md.sensor_longitude_deg = 128.426759042045;
  md.sensor_true_altitude_m = 14190.72;
  md.sensor_hfov_deg = 144.5713;
  md.sensor_vfov_deg = 152.6436;
  md.sensor_relative_azimuth_deg = 160.719211474396;
  md.sensor_relative_elevation_deg = -168.792324833941;
  md.sensor_relative_roll_deg = 176.865437690572;
  md.slant_range_m = 68590.98;
  md.frame_center_latitude_deg = -10.5423886331461;
  md.frame_center_longitude_deg = 29.157890122923;
  md.frame_center_elevation_m = 3216.037;
  return md;
}

// Quantisation steps of the mappings (ST 0601: signed n bits over +-R, unsigned over a..b).
double SignedStep(int bits, double range) { return 2 * range / (std::ldexp(1.0, bits) - 2); }
double UnsignedStep(int bits, double lo, double hi) {
  return (hi - lo) / (std::ldexp(1.0, bits) - 1);
}
const double kHeadingStep = UnsignedStep(16, 0, 360);
const double kPitchStep = SignedStep(16, 20);
const double kRollStep = SignedStep(16, 50);
const double kFullStep = SignedStep(32, 90);  // tags 90, 91, 13, 23
const double kLonStep = SignedStep(32, 180);  // tags 14, 24, 19
const double kAltStep = UnsignedStep(16, -900, 19000);
const double kFovStep = UnsignedStep(16, 0, 180);
const double kAzStep = UnsignedStep(32, 0, 360);  // tags 18, 20
const double kSlantStep = UnsignedStep(32, 0, 5e6);

// |a - b| within half a step (plus a rounding allowance far below one step).
void ExpectWithinHalfStep(double decoded, double original, double step, const char* what) {
  EXPECT_LE(std::abs(decoded - original), 0.5 * step * (1 + 1e-6)) << what;
}
void ExpectAngleWithinHalfStep(double decoded, double original, double step, const char* what) {
  EXPECT_LE(std::abs(Wrap180(decoded - original)), 0.5 * step * (1 + 1e-6)) << what;
}

// The items of a well-formed packet, parsed here independently of the decoder.
std::vector<std::pair<uint32_t, std::string>> ItemsOf(const std::string& packet) {
  size_t pos = 16;
  auto ber = [&packet, &pos]() {
    const auto first = static_cast<unsigned char>(packet.at(pos++));
    if (first < 0x80) return size_t{first};
    size_t n = first & 0x7F, length = 0;
    while (n-- > 0) length = (length << 8) | static_cast<unsigned char>(packet.at(pos++));
    return length;
  };
  const size_t end = ber() + pos;
  EXPECT_EQ(end, packet.size());
  std::vector<std::pair<uint32_t, std::string>> items;
  while (pos < end) {
    uint32_t tag = 0;
    unsigned char b = 0;
    do {
      b = static_cast<unsigned char>(packet.at(pos++));
      tag = (tag << 7) | (b & 0x7F);
    } while (b & 0x80);
    const size_t length = ber();
    items.emplace_back(tag, packet.substr(pos, length));
    pos += length;
  }
  return items;
}

// The value of `tag` in `packet`; "<absent>" when it has none.
std::string ValueOf(const std::string& packet, uint32_t tag) {
  for (const auto& [t, v] : ItemsOf(packet)) {
    if (t == tag) return v;
  }
  return "<absent>";
}

std::string Ber(size_t length) {
  if (length < 128) return std::string(1, static_cast<char>(length));
  std::string bytes;
  for (size_t l = length; l != 0; l >>= 8) bytes.insert(bytes.begin(), static_cast<char>(l & 0xFF));
  return static_cast<char>(0x80 | bytes.size()) + bytes;
}

// A packet of raw item bytes (tags, lengths and values already encoded) and a correct checksum.
std::string Packet(const std::string& items) {
  const std::string body = items + "\x01\x02" + std::string(2, '\0');
  std::string p = std::string(kUasLocalSetKey) + Ber(body.size()) + body;
  const uint16_t bcc = Checksum(std::string_view(p).substr(0, p.size() - 2));
  p[p.size() - 2] = static_cast<char>(bcc >> 8);
  p[p.size() - 1] = static_cast<char>(bcc & 0xFF);
  return p;
}

// A packet's items re-encoded without some tags (and with a fresh checksum).
std::string Without(const std::string& packet, const std::vector<uint32_t>& drop) {
  std::string items;
  for (const auto& [tag, value] : ItemsOf(packet)) {
    if (tag == kChecksum) continue;
    bool dropped = false;
    for (uint32_t d : drop) dropped = dropped || d == tag;
    if (dropped) continue;
    items += static_cast<char>(tag) + Ber(value.size()) + value;  // tags < 128 here
  }
  return Packet(items);
}

std::string Item(uint32_t tag, const std::string& value) {
  return static_cast<char>(tag) + Ber(value.size()) + value;
}

FrameMetadata TypicalRow() {
  FrameMetadata md;
  md.frame = 1;
  md.precision_time_stamp_us = 1704067200000000;
  md.platform_heading_deg = 162;
  md.platform_pitch_deg = 1.5;
  md.platform_roll_deg = -8.026481563120342;
  md.sensor_latitude_deg = 51.074127654933896;
  md.sensor_longitude_deg = -1.802189353526087;
  md.sensor_true_altitude_m = 320.01915788286306;
  md.sensor_hfov_deg = 10;
  md.sensor_vfov_deg = 5.634776630574003;
  md.sensor_relative_azimuth_deg = 275.13657263106705;
  md.sensor_relative_elevation_deg = -14.014212566453324;
  md.sensor_relative_roll_deg = -0.004596361339167743;
  md.slant_range_m = 533.7305032740827;
  md.frame_center_latitude_deg = 51.07509993169659;
  md.frame_center_longitude_deg = -1.79529986762841;
  md.frame_center_elevation_m = 119.99999999911432;
  return md;
}

TEST(Misb0601Test, ChecksumMatchesTheSpecificationsSampleAndTheExamplePackets) {
  // The sample of the checksum algorithm: 06 0E 2B 34 02 00 81 BB -> 0xB4FD.
  EXPECT_EQ(Checksum(Hex("06 0E 2B 34 02 00 81 BB")), 0xB4FD);
  EXPECT_EQ(kTable10.size(), 228u);
  EXPECT_EQ(kTable11.size(), 114u);
  EXPECT_EQ(Checksum(std::string_view(kTable10).substr(0, kTable10.size() - 2)), 0x3E1E);
  EXPECT_EQ(Checksum(std::string_view(kTable11).substr(0, kTable11.size() - 2)), 0x5C2B);
  EXPECT_EQ(Checksum(""), 0);
}

TEST(Misb0601Test, ExamplePacketsDecodeToTheDocumentedValues) {
  const FrameMetadata want = ExampleValues();
  for (const std::string* packet : {&kTable10, &kTable11}) {
    const DecodedPacket p = DecodePacket(*packet);
    ASSERT_TRUE(p.ok()) << p.error;
    EXPECT_EQ(p.size, packet->size());
    EXPECT_EQ(p.version, 6);
    const FrameMetadata& md = p.metadata;
    EXPECT_EQ(md.precision_time_stamp_us, 1231798102000000);  // 2009-01-12T22:08:22Z
    ExpectWithinHalfStep(md.platform_heading_deg, want.platform_heading_deg, kHeadingStep, "5");
    ExpectWithinHalfStep(md.platform_pitch_deg, want.platform_pitch_deg, kPitchStep, "6");
    ExpectWithinHalfStep(md.platform_roll_deg, want.platform_roll_deg, kRollStep, "7");
    ExpectWithinHalfStep(md.sensor_latitude_deg, want.sensor_latitude_deg, kFullStep, "13");
    ExpectWithinHalfStep(md.sensor_longitude_deg, want.sensor_longitude_deg, kLonStep, "14");
    ExpectWithinHalfStep(md.sensor_true_altitude_m, want.sensor_true_altitude_m, kAltStep, "15");
    ExpectWithinHalfStep(md.sensor_hfov_deg, want.sensor_hfov_deg, kFovStep, "16");
    ExpectWithinHalfStep(md.sensor_vfov_deg, want.sensor_vfov_deg, kFovStep, "17");
    ExpectWithinHalfStep(md.sensor_relative_azimuth_deg, want.sensor_relative_azimuth_deg, kAzStep,
                         "18");
    ExpectWithinHalfStep(md.sensor_relative_elevation_deg, want.sensor_relative_elevation_deg,
                         kLonStep, "19");
    ExpectWithinHalfStep(md.sensor_relative_roll_deg, want.sensor_relative_roll_deg, kAzStep, "20");
    // Tag 21: the example's bytes 03 83 09 26 are 3 counts (0.0035 m) above the nearest integer
    // to 68590.98 m (03 83 09 23); they decode to 68590.9833, the documented 68590.98 to its two
    // decimals.
    EXPECT_DOUBLE_EQ(md.slant_range_m, 0x03830926 * 5e6 / 4294967295.0);
    EXPECT_NEAR(md.slant_range_m, want.slant_range_m, 0.005);
    ExpectWithinHalfStep(md.frame_center_latitude_deg, want.frame_center_latitude_deg, kFullStep,
                         "23");
    ExpectWithinHalfStep(md.frame_center_longitude_deg, want.frame_center_longitude_deg, kLonStep,
                         "24");
    ExpectWithinHalfStep(md.frame_center_elevation_m, want.frame_center_elevation_m, kAltStep, "25");
    // The rounded figures printed in the standard's example table.
    EXPECT_NEAR(md.platform_heading_deg, 159.9744, 1e-4);
    EXPECT_NEAR(md.sensor_latitude_deg, 60.17682297, 1e-8);
    EXPECT_NEAR(md.slant_range_m, 68590.98, 0.01);
    EXPECT_TRUE(p.invalid_tags.empty());
  }
  // Items this decoder does not interpret are skipped, in packet order.
  EXPECT_EQ(DecodePacket(kTable10).unknown_tags, (std::vector<uint32_t>{3, 10, 11, 12, 22, 48, 94}));
  EXPECT_EQ(DecodePacket(kTable11).unknown_tags, (std::vector<uint32_t>{22}));
  EXPECT_TRUE(DecodePacket(kTable11).Has(kChecksum));
  EXPECT_FALSE(DecodePacket(kTable11).Has(kPlatformPitchFull));
}

TEST(Misb0601Test, EncodesTheDocumentedExampleValuesToTheExampleBytes) {
  const std::string mine = EncodePacket(ExampleValues());
  for (uint32_t tag : {2u, 5u, 6u, 7u, 13u, 14u, 15u, 16u, 17u, 18u, 19u, 20u, 23u, 24u, 25u}) {
    EXPECT_EQ(ValueOf(mine, tag), ValueOf(kTable11, tag)) << "tag " << tag;
  }
  // Tag 21: round(68590.98 * (2^32 - 1) / 5e6) = 0x03830923; the example packet holds 0x03830926
  // (see ExamplePacketsDecodeToTheDocumentedValues).
  EXPECT_EQ(ValueOf(mine, kSlantRange), Hex("03 83 09 23"));
  EXPECT_EQ(ValueOf(kTable11, kSlantRange), Hex("03 83 09 26"));
}

TEST(Misb0601Test, PacketLayoutKeyLengthOrderVersionChecksum) {
  const std::string p = EncodePacket(TypicalRow());
  EXPECT_EQ(p.substr(0, 16), std::string(kUasLocalSetKey));
  // Every item present is 113 bytes of value: the short form (long forms: the example of
  // Table 10, BadLengthsAreRejectedSafely, UnknownTagsAreSkipped).
  EXPECT_EQ(static_cast<unsigned char>(p[16]), 113);
  EXPECT_EQ(p.size(), 16u + 1u + 113u);
  std::vector<uint32_t> tags;
  for (const auto& item : ItemsOf(p)) tags.push_back(item.first);
  EXPECT_EQ(tags, (std::vector<uint32_t>{2, 5, 6, 7, 13, 14, 15, 16, 17, 18, 19, 20, 21, 23, 24, 25,
                                         65, 75, 78, 90, 91, 1}));
  EXPECT_EQ(ValueOf(p, kVersionNumber), std::string(1, static_cast<char>(17)));
  EXPECT_EQ(ValueOf(p, kChecksum).size(), 2u);
  EXPECT_EQ(p.substr(p.size() - 4, 2), "\x01\x02");
  const uint16_t bcc = Checksum(std::string_view(p).substr(0, p.size() - 2));
  EXPECT_EQ(static_cast<unsigned char>(p[p.size() - 2]), bcc >> 8);
  EXPECT_EQ(static_cast<unsigned char>(p[p.size() - 1]), bcc & 0xFF);
  // The time stamp, big-endian.
  EXPECT_EQ(ValueOf(p, kPrecisionTimeStamp), Hex("00 06 0D D7 10 21 20 00"));
}

TEST(Misb0601Test, RoundTripOfEveryFieldWithinHalfAQuantisationStep) {
  std::mt19937_64 rng(601);
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  for (int i = 0; i < 2000; ++i) {
    FrameMetadata md;
    md.frame = i + 1;
    md.precision_time_stamp_us = static_cast<int64_t>(rng() >> 1);
    md.platform_heading_deg = uniform(0, 360);
    md.platform_pitch_deg = uniform(-90, 90);
    md.platform_roll_deg = uniform(-90, 90);
    md.sensor_latitude_deg = uniform(-90, 90);
    md.sensor_longitude_deg = uniform(-180, 180);
    md.sensor_true_altitude_m = uniform(-900, 19000);
    md.sensor_hfov_deg = uniform(0, 180);
    md.sensor_vfov_deg = uniform(0, 180);
    md.sensor_relative_azimuth_deg = uniform(0, 360);
    md.sensor_relative_elevation_deg = uniform(-180, 180);
    md.sensor_relative_roll_deg = uniform(-180, 180);
    md.slant_range_m = uniform(0, 5e6);
    md.frame_center_latitude_deg = uniform(-90, 90);
    md.frame_center_longitude_deg = uniform(-180, 180);
    md.frame_center_elevation_m = uniform(-900, 19000);
    if (i == 0) {  // the ends of the ranges
      md.platform_pitch_deg = md.sensor_latitude_deg = 90;
      md.platform_roll_deg = md.frame_center_latitude_deg = -90;
      md.sensor_longitude_deg = 180;
      md.frame_center_longitude_deg = -180;
      md.sensor_true_altitude_m = 19000;
      md.frame_center_elevation_m = -900;
      md.sensor_hfov_deg = 180;
      md.sensor_vfov_deg = 0;
      md.slant_range_m = 5e6;
      md.sensor_relative_elevation_deg = -180;
      md.precision_time_stamp_us = std::numeric_limits<int64_t>::max();
    }
    const DecodedPacket p = DecodePacket(EncodePacket(md));
    ASSERT_TRUE(p.ok()) << p.error;
    // Only the short pitch / roll tags flag a value outside +-20 / +-50.
    std::vector<uint32_t> flagged;
    if (std::abs(md.platform_pitch_deg) > 20) flagged.push_back(kPlatformPitch);
    if (std::abs(md.platform_roll_deg) > 50) flagged.push_back(kPlatformRoll);
    EXPECT_EQ(p.invalid_tags, flagged);
    EXPECT_TRUE(p.unknown_tags.empty());
    EXPECT_EQ(p.version, kVersion);
    const FrameMetadata& d = p.metadata;
    EXPECT_EQ(d.precision_time_stamp_us, md.precision_time_stamp_us);
    ExpectAngleWithinHalfStep(d.platform_heading_deg, md.platform_heading_deg, kHeadingStep, "5");
    EXPECT_GE(d.platform_heading_deg, 0);
    EXPECT_LT(d.platform_heading_deg, 360);
    ExpectWithinHalfStep(d.platform_pitch_deg, md.platform_pitch_deg, kFullStep, "90");
    ExpectWithinHalfStep(d.platform_roll_deg, md.platform_roll_deg, kFullStep, "91");
    ExpectWithinHalfStep(d.sensor_latitude_deg, md.sensor_latitude_deg, kFullStep, "13");
    ExpectWithinHalfStep(d.sensor_longitude_deg, md.sensor_longitude_deg, kLonStep, "14");
    ExpectWithinHalfStep(d.sensor_true_altitude_m, md.sensor_true_altitude_m, kAltStep, "75");
    ExpectWithinHalfStep(d.sensor_hfov_deg, md.sensor_hfov_deg, kFovStep, "16");
    ExpectWithinHalfStep(d.sensor_vfov_deg, md.sensor_vfov_deg, kFovStep, "17");
    ExpectAngleWithinHalfStep(d.sensor_relative_azimuth_deg, md.sensor_relative_azimuth_deg,
                              kAzStep, "18");
    ExpectAngleWithinHalfStep(d.sensor_relative_elevation_deg, md.sensor_relative_elevation_deg,
                              kLonStep, "19");
    ExpectAngleWithinHalfStep(d.sensor_relative_roll_deg, md.sensor_relative_roll_deg, kAzStep,
                              "20");
    EXPECT_GT(d.sensor_relative_roll_deg, -180);
    EXPECT_LE(d.sensor_relative_roll_deg, 180);
    ExpectWithinHalfStep(d.slant_range_m, md.slant_range_m, kSlantStep, "21");
    ExpectWithinHalfStep(d.frame_center_latitude_deg, md.frame_center_latitude_deg, kFullStep,
                         "23");
    ExpectWithinHalfStep(d.frame_center_longitude_deg, md.frame_center_longitude_deg, kLonStep,
                         "24");
    ExpectWithinHalfStep(d.frame_center_elevation_m, md.frame_center_elevation_m, kAltStep, "78");
    EXPECT_EQ(d.frame, 0);  // not part of ST 0601

    // The fallback tags alone (6/7 for pitch/roll inside their ranges, 15 and 25 for the
    // altitudes) give the same values within their own steps.
    FrameMetadata shortRange = md;
    shortRange.platform_pitch_deg = uniform(-20, 20);
    shortRange.platform_roll_deg = uniform(-50, 50);
    const DecodedPacket q =
        DecodePacket(Without(EncodePacket(shortRange), {kPlatformPitchFull, kPlatformRollFull,
                                                        kSensorEllipsoidHeight, kFrameCenterHae}));
    ASSERT_TRUE(q.ok()) << q.error;
    ExpectWithinHalfStep(q.metadata.platform_pitch_deg, shortRange.platform_pitch_deg, kPitchStep,
                         "6");
    ExpectWithinHalfStep(q.metadata.platform_roll_deg, shortRange.platform_roll_deg, kRollStep, "7");
    ExpectWithinHalfStep(q.metadata.sensor_true_altitude_m, md.sensor_true_altitude_m, kAltStep,
                         "15");
    ExpectWithinHalfStep(q.metadata.frame_center_elevation_m, md.frame_center_elevation_m,
                         kAltStep, "25");
  }
}

TEST(Misb0601Test, NaNWritesTheErrorValueOrLeavesAnUnsignedItemOut) {
  FrameMetadata md = TypicalRow();
  md.slant_range_m = md.frame_center_latitude_deg = md.frame_center_longitude_deg =
      md.frame_center_elevation_m = kNaN;  // the optical axis misses the ground
  md.platform_pitch_deg = kNaN;
  const std::string p = EncodePacket(md);
  EXPECT_EQ(ValueOf(p, kFrameCenterLatitude), Hex("80 00 00 00"));
  EXPECT_EQ(ValueOf(p, kFrameCenterLongitude), Hex("80 00 00 00"));
  EXPECT_EQ(ValueOf(p, kPlatformPitch), Hex("80 00"));
  EXPECT_EQ(ValueOf(p, kPlatformPitchFull), Hex("80 00 00 00"));
  EXPECT_EQ(ValueOf(p, kSlantRange), "<absent>");  // unsigned: no error value in ST 0601
  EXPECT_EQ(ValueOf(p, kFrameCenterElevation), "<absent>");
  EXPECT_EQ(ValueOf(p, kFrameCenterHae), "<absent>");

  const DecodedPacket d = DecodePacket(p);
  ASSERT_TRUE(d.ok()) << d.error;
  EXPECT_TRUE(std::isnan(d.metadata.slant_range_m));
  EXPECT_TRUE(std::isnan(d.metadata.frame_center_latitude_deg));
  EXPECT_TRUE(std::isnan(d.metadata.frame_center_longitude_deg));
  EXPECT_TRUE(std::isnan(d.metadata.frame_center_elevation_m));
  EXPECT_TRUE(std::isnan(d.metadata.platform_pitch_deg));
  EXPECT_EQ(d.invalid_tags, (std::vector<uint32_t>{6, 23, 24, 90}));
  EXPECT_FALSE(d.Has(kSlantRange));
  EXPECT_TRUE(d.Has(kFrameCenterLatitude));
  // The rest of the row is intact.
  EXPECT_NEAR(d.metadata.sensor_latitude_deg, md.sensor_latitude_deg, kFullStep);
  EXPECT_NEAR(d.metadata.platform_roll_deg, md.platform_roll_deg, kFullStep);

  // Every field NaN: the signed items hold their error values, the unsigned ones are left out.
  FrameMetadata none;
  none.platform_heading_deg = none.platform_pitch_deg = none.platform_roll_deg = kNaN;
  none.sensor_latitude_deg = none.sensor_longitude_deg = none.sensor_true_altitude_m = kNaN;
  none.sensor_hfov_deg = none.sensor_vfov_deg = kNaN;
  none.sensor_relative_azimuth_deg = none.sensor_relative_elevation_deg = kNaN;
  none.sensor_relative_roll_deg = none.slant_range_m = kNaN;
  none.frame_center_latitude_deg = none.frame_center_longitude_deg = kNaN;
  none.frame_center_elevation_m = kNaN;
  const DecodedPacket all = DecodePacket(EncodePacket(none));
  ASSERT_TRUE(all.ok()) << all.error;
  EXPECT_EQ(all.tags, (std::vector<uint32_t>{2, 6, 7, 13, 14, 19, 23, 24, 65, 90, 91, 1}));
  EXPECT_EQ(all.invalid_tags, (std::vector<uint32_t>{6, 7, 13, 14, 19, 23, 24, 90, 91}));
  for (double v : {all.metadata.platform_heading_deg, all.metadata.platform_pitch_deg,
                   all.metadata.sensor_latitude_deg, all.metadata.sensor_true_altitude_m,
                   all.metadata.sensor_relative_roll_deg, all.metadata.frame_center_elevation_m}) {
    EXPECT_TRUE(std::isnan(v));
  }
}

TEST(Misb0601Test, OutOfRangeValuesWrappedOrFlagged) {
  FrameMetadata md = TypicalRow();
  md.platform_pitch_deg = 35;     // outside tag 6's +-20: tag 6 flags it, tag 90 carries it
  md.platform_roll_deg = -70;     // outside tag 7's +-50: tag 91 carries it
  md.sensor_latitude_deg = 95;    // outside +-90: error value
  md.sensor_true_altitude_m = 19500;  // above 19000 m: tags 15 and 75 left out
  md.sensor_hfov_deg = 181;       // left out
  md.platform_heading_deg = -10;  // circular: 350
  md.sensor_relative_azimuth_deg = 370;     // 10
  md.sensor_relative_elevation_deg = 190;   // -170
  md.sensor_relative_roll_deg = -30;        // 330 on the wire
  const std::string p = EncodePacket(md);
  EXPECT_EQ(ValueOf(p, kPlatformPitch), Hex("80 00"));
  EXPECT_EQ(ValueOf(p, kPlatformRoll), Hex("80 00"));
  EXPECT_EQ(ValueOf(p, kSensorLatitude), Hex("80 00 00 00"));
  EXPECT_EQ(ValueOf(p, kSensorTrueAltitude), "<absent>");
  EXPECT_EQ(ValueOf(p, kSensorEllipsoidHeight), "<absent>");
  EXPECT_EQ(ValueOf(p, kSensorHfov), "<absent>");
  const DecodedPacket d = DecodePacket(p);
  ASSERT_TRUE(d.ok()) << d.error;
  ExpectWithinHalfStep(d.metadata.platform_pitch_deg, 35, kFullStep, "90");
  ExpectWithinHalfStep(d.metadata.platform_roll_deg, -70, kFullStep, "91");
  EXPECT_TRUE(std::isnan(d.metadata.sensor_latitude_deg));
  EXPECT_TRUE(std::isnan(d.metadata.sensor_true_altitude_m));
  EXPECT_TRUE(std::isnan(d.metadata.sensor_hfov_deg));
  ExpectWithinHalfStep(d.metadata.platform_heading_deg, 350, kHeadingStep, "5");
  ExpectWithinHalfStep(d.metadata.sensor_relative_azimuth_deg, 10, kAzStep, "18");
  ExpectWithinHalfStep(d.metadata.sensor_relative_elevation_deg, -170, kLonStep, "19");
  ExpectWithinHalfStep(d.metadata.sensor_relative_roll_deg, -30, kAzStep, "20");
  const DecodedPacket raw = DecodePacket(Without(p, {kSensorRelativeRoll}));
  EXPECT_TRUE(std::isnan(raw.metadata.sensor_relative_roll_deg));
  const std::string roll = ValueOf(p, kSensorRelativeRoll);  // 330 deg of 0..360 in 32 bits
  EXPECT_EQ(roll, Hex("EA AA AA AA"));

  // Roll beyond +-90 fits neither tag.
  md.platform_roll_deg = 120;
  const DecodedPacket r = DecodePacket(EncodePacket(md));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(std::isnan(r.metadata.platform_roll_deg));
  EXPECT_EQ(r.invalid_tags, (std::vector<uint32_t>{6, 7, 13, 91}));

  FrameMetadata before_1970 = TypicalRow();
  before_1970.precision_time_stamp_us = -1;
  EXPECT_THROW(EncodePacket(before_1970), std::invalid_argument);
}

TEST(Misb0601Test, EveryFlippedByteIsDetected) {
  const std::string good = EncodePacket(TypicalRow());
  ASSERT_TRUE(DecodePacket(good).ok());
  for (size_t i = 0; i < good.size(); ++i) {
    for (unsigned mask : {0x01u, 0x80u, 0xFFu, 0x5Au}) {
      std::string bad = good;
      bad[i] = static_cast<char>(static_cast<unsigned char>(bad[i]) ^ mask);
      const DecodedPacket d = DecodePacket(bad);
      EXPECT_FALSE(d.ok()) << "byte " << i << " ^ " << mask;
      EXPECT_FALSE(d.error.empty());
      EXPECT_TRUE(std::isnan(d.metadata.sensor_latitude_deg));  // nothing of it is trusted
      if (i >= 18 && i < good.size() - 4) {
        EXPECT_EQ(d.status, PacketStatus::kBadChecksum) << "byte " << i;
      }
      int failed = 0;
      DecodeStream(bad, &failed);
      EXPECT_GE(failed, 1);
    }
  }
  std::string bad_sum = good;
  bad_sum.back() = static_cast<char>(bad_sum.back() ^ 1);
  EXPECT_EQ(DecodePacket(bad_sum).status, PacketStatus::kBadChecksum);
  EXPECT_STREQ(ToString(PacketStatus::kBadChecksum), "bad checksum");
}

TEST(Misb0601Test, TruncatedPacketsAreRejected) {
  const std::string good = EncodePacket(TypicalRow());
  for (size_t n = 0; n < good.size(); ++n) {
    // A heap buffer of exactly n bytes, so that a read past its end is caught by AddressSanitizer
    // (the sanitizer build, README.md "Development").
    const std::vector<char> buffer(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    const std::string_view cut(buffer.data(), buffer.size());
    const DecodedPacket d = DecodePacket(cut);
    EXPECT_EQ(d.status, PacketStatus::kTruncated) << n << " bytes: " << d.error;
    EXPECT_FALSE(d.error.empty());
    int failed = 0;
    const std::vector<DecodedPacket> s = DecodeStream(cut, &failed);
    EXPECT_EQ(failed, n == 0 ? 0 : 1) << n;
    ASSERT_EQ(s.size(), n == 0 ? 0u : 1u) << n;
    if (n > 0) {
      EXPECT_EQ(s[0].status, PacketStatus::kTruncated) << n;
    }
  }
}

TEST(Misb0601Test, BadLengthsAreRejectedSafely) {
  const std::string key(kUasLocalSetKey);
  // The packet's BER length.
  EXPECT_EQ(DecodePacket(key + Hex("80 01 02 00 00")).status, PacketStatus::kBadLength);  // indefinite
  EXPECT_EQ(DecodePacket(key + Hex("89 00 00 00 00 00 00 00 00 04 01 02 00 00")).status,
            PacketStatus::kBadLength);  // 9 length bytes
  EXPECT_EQ(DecodePacket(key + Hex("88 FF FF FF FF FF FF FF FF 01 02 00 00")).status,
            PacketStatus::kTruncated);  // 2^64 - 1 bytes
  EXPECT_EQ(DecodePacket(key + Hex("84 00 01 00 00 01 02 00 00")).status, PacketStatus::kTruncated);
  EXPECT_EQ(DecodePacket(key + Hex("05 01 02 00 00")).status, PacketStatus::kTruncated);
  EXPECT_EQ(DecodePacket(key + Hex("00")).status, PacketStatus::kMissingChecksum);
  // A non-minimal long form is still BER: accepted.
  const std::string good = EncodePacket(TypicalRow());
  const std::string body = good.substr(17);
  std::string long_form = key + Hex("82 00") + static_cast<char>(body.size()) + body;
  const uint16_t bcc = Checksum(std::string_view(long_form).substr(0, long_form.size() - 2));
  long_form[long_form.size() - 2] = static_cast<char>(bcc >> 8);
  long_form[long_form.size() - 1] = static_cast<char>(bcc & 0xFF);
  EXPECT_TRUE(DecodePacket(long_form).ok()) << DecodePacket(long_form).error;

  // Items whose lengths run past the checksum, with a checksum that is right for the bytes.
  const std::string t2 = Item(kPrecisionTimeStamp, Hex("00 00 00 00 00 00 00 01"));
  EXPECT_EQ(DecodePacket(Packet(t2 + Hex("0D 7F 00 00 00 00"))).status, PacketStatus::kBadItem);
  EXPECT_EQ(DecodePacket(Packet(t2 + Hex("0D 84 FF FF FF FF 00"))).status, PacketStatus::kBadItem);
  EXPECT_EQ(DecodePacket(Packet(t2 + Hex("0D 89 00"))).status, PacketStatus::kBadItem);
  EXPECT_EQ(DecodePacket(Packet(t2 + Hex("0D 04 00 00 00"))).status, PacketStatus::kBadItem);
  EXPECT_EQ(DecodePacket(Packet(t2 + Hex("0D"))).status, PacketStatus::kBadItem);
  EXPECT_EQ(DecodePacket(Packet(t2 + Hex("81 82 83 84 05 00"))).status, PacketStatus::kBadItem);
  EXPECT_EQ(DecodePacket(Packet(t2 + Hex("81"))).status, PacketStatus::kBadItem);
  // A checksum item before the last one.
  EXPECT_EQ(DecodePacket(Packet(Hex("01 02 00 00") + t2)).status, PacketStatus::kBadItem);
  // No checksum at the end.
  EXPECT_EQ(DecodePacket(key + Ber(t2.size()) + t2).status, PacketStatus::kMissingChecksum);
  const std::string odd = key + Ber(t2.size() + 4) + t2 + Hex("01 03 00 00");
  EXPECT_EQ(DecodePacket(odd).status, PacketStatus::kMissingChecksum);
  EXPECT_EQ(DecodePacket(Hex("06 0E 2B 34 02 0B 01 01 0E 01 03 01 02 00 00 00 00")).status,
            PacketStatus::kNotUasLocalSet);  // another key
  EXPECT_EQ(DecodePacket("not klv").status, PacketStatus::kNotUasLocalSet);

  // A known item of the wrong length is flagged, the packet stays usable.
  const DecodedPacket w = DecodePacket(Packet(t2 + Hex("0D 03 00 00 01") + Hex("0E 04 00 00 00 01") +
                                              Hex("41 02 00 11") + Hex("02 01 00")));
  ASSERT_TRUE(w.ok()) << w.error;
  EXPECT_TRUE(std::isnan(w.metadata.sensor_latitude_deg));
  EXPECT_NEAR(w.metadata.sensor_longitude_deg, 180.0 / 2147483647.0, 1e-15);
  EXPECT_EQ(w.version, -1);
  EXPECT_EQ(w.metadata.precision_time_stamp_us, 0);  // the second, bad tag 2 wins
  EXPECT_EQ(w.invalid_tags, (std::vector<uint32_t>{13, 65, 2}));
  // A time stamp beyond int64 (>= 2^63 microseconds) is flagged.
  const DecodedPacket big = DecodePacket(Packet(Item(kPrecisionTimeStamp, Hex("80 00 00 00 00 00 00 00"))));
  ASSERT_TRUE(big.ok());
  EXPECT_EQ(big.invalid_tags, (std::vector<uint32_t>{2}));
}

TEST(Misb0601Test, UnknownTagsAreSkipped) {
  const FrameMetadata md = TypicalRow();
  const std::string plain = EncodePacket(md);
  std::string items;
  for (const auto& [tag, value] : ItemsOf(plain)) {
    if (tag == kChecksum) continue;
    items += Item(tag, value);
    if (tag == kPrecisionTimeStamp) {
      items += Item(3, "MISSION01");                                   // Mission ID
      items += Item(48, Hex("01 01 01 02 01 07 03 04 2F 2F 55 53"));   // a nested security set
      items += Hex("81 10") + Ber(200) + std::string(200, '\x7F');     // tag 144: 2-byte BER-OID
      items += Hex("FF FF 7F 00");                                     // tag 2^21 - 1, empty
    }
  }
  items += Item(127, "");
  const DecodedPacket d = DecodePacket(Packet(items));
  ASSERT_TRUE(d.ok()) << d.error;
  EXPECT_EQ(d.unknown_tags, (std::vector<uint32_t>{3, 48, 144, (1u << 21) - 1, 127}));
  const DecodedPacket ref = DecodePacket(plain);
  EXPECT_EQ(d.metadata.precision_time_stamp_us, ref.metadata.precision_time_stamp_us);
  EXPECT_EQ(d.metadata.sensor_latitude_deg, ref.metadata.sensor_latitude_deg);
  EXPECT_EQ(d.metadata.slant_range_m, ref.metadata.slant_range_m);
  EXPECT_EQ(d.metadata.frame_center_elevation_m, ref.metadata.frame_center_elevation_m);
  EXPECT_EQ(d.tags.size(), ref.tags.size() + 5);
}

TEST(Misb0601Test, StreamIsSplitByKeyAndLengthAndCorruptPacketsAreSkipped) {
  FrameMetadata a = TypicalRow(), b = TypicalRow(), c = TypicalRow();
  b.precision_time_stamp_us += 200000;
  c.precision_time_stamp_us += 400000;
  const std::string pa = EncodePacket(a), pb = EncodePacket(b), pc = EncodePacket(c);
  std::string corrupt = pb;
  corrupt[40] = static_cast<char>(corrupt[40] ^ 0x10);
  const std::string garbage = "hello";
  const std::string stream =
      pa + kTable11 + garbage + corrupt + pc + pb.substr(0, 40);  // the last one cut off

  const std::vector<PacketSlice> slices = SplitPackets(stream);
  ASSERT_EQ(slices.size(), 6u);
  size_t at = 0;
  for (const PacketSlice& s : slices) {
    EXPECT_EQ(s.offset, at);
    at += s.bytes.size();
  }
  EXPECT_EQ(at, stream.size());
  EXPECT_EQ(slices[2].status, PacketStatus::kNotUasLocalSet);
  EXPECT_EQ(slices[2].bytes, garbage);
  EXPECT_EQ(slices[5].status, PacketStatus::kTruncated);

  int failed = -1;
  const std::vector<DecodedPacket> d = DecodeStream(stream, &failed);
  ASSERT_EQ(d.size(), 6u);
  EXPECT_EQ(failed, 3);
  EXPECT_TRUE(d[0].ok());
  EXPECT_EQ(d[0].metadata.precision_time_stamp_us, a.precision_time_stamp_us);
  EXPECT_TRUE(d[1].ok());
  EXPECT_EQ(d[1].version, 6);
  EXPECT_EQ(d[2].status, PacketStatus::kNotUasLocalSet);
  EXPECT_EQ(d[2].offset, pa.size() + kTable11.size());
  EXPECT_EQ(d[3].status, PacketStatus::kBadChecksum);
  EXPECT_NE(d[3].error.find("at byte " + std::to_string(d[3].offset)), std::string::npos)
      << d[3].error;
  EXPECT_TRUE(d[4].ok());
  EXPECT_EQ(d[4].metadata.precision_time_stamp_us, c.precision_time_stamp_us);
  EXPECT_EQ(d[4].offset, pa.size() + kTable11.size() + garbage.size() + corrupt.size());
  EXPECT_EQ(d[5].status, PacketStatus::kTruncated);

  // A corrupted BER length: the decoder re-synchronises on the next key.
  std::string short_length = pa;
  short_length[16] = static_cast<char>(short_length[16] - 20);
  int failed2 = 0;
  const std::vector<DecodedPacket> r = DecodeStream(short_length + pb + pc, &failed2);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_FALSE(r[0].ok());
  EXPECT_EQ(r[1].status, PacketStatus::kNotUasLocalSet);  // the rest of the first packet
  EXPECT_TRUE(r[2].ok());
  EXPECT_EQ(r[2].metadata.precision_time_stamp_us, b.precision_time_stamp_us);
  EXPECT_TRUE(r[3].ok());
  EXPECT_EQ(failed2, 2);

  std::string long_length = pa;
  long_length[16] = static_cast<char>(0x7F);  // runs into the next packet: bad checksum there
  const std::vector<DecodedPacket> l = DecodeStream(long_length + pb + pc);
  ASSERT_GE(l.size(), 2u);
  EXPECT_FALSE(l[0].ok());
  EXPECT_TRUE(l.back().ok());
  EXPECT_EQ(l.back().metadata.precision_time_stamp_us, c.precision_time_stamp_us);

  EXPECT_TRUE(DecodeStream("").empty());
  EXPECT_TRUE(SplitPackets("").empty());
}

TEST(Misb0601Test, RandomBytesNeverCrash) {
  std::mt19937 rng(7);
  const std::string good = EncodePacket(TypicalRow());
  int ok = 0, bad = 0;
  for (int i = 0; i < 3000; ++i) {
    std::string s = good + good;
    const int edits = 1 + static_cast<int>(rng() % 8);
    for (int e = 0; e < edits; ++e) s[rng() % s.size()] = static_cast<char>(rng());
    s.resize(rng() % (s.size() + 1));
    const std::vector<char> buffer(s.begin(), s.end());  // exactly its bytes on the heap
    const std::string_view bytes(buffer.data(), buffer.size());
    int failed = 0;
    const std::vector<DecodedPacket> d = DecodeStream(bytes, &failed);
    size_t covered = 0;
    for (const DecodedPacket& p : d) covered += p.size;
    EXPECT_EQ(covered, bytes.size());
    for (const DecodedPacket& p : d) (p.ok() ? ok : bad) += 1;
    EXPECT_EQ(failed, static_cast<int>(d.size()) - static_cast<int>(
                          std::count_if(d.begin(), d.end(), [](const auto& p) { return p.ok(); })));
    DecodePacket(bytes);
  }
  EXPECT_GT(ok, 100);
  EXPECT_GT(bad, 1000);
}

}  // namespace
}  // namespace skytrack::geometry::misb0601
