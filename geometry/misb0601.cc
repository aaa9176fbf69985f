#include "geometry/misb0601.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "geometry/attitude.h"

namespace skytrack::geometry::misb0601 {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One integer-mapped item: `bytes` big-endian bytes; signed over [lo, hi] = [-R, R] with the
// error value -2^(8 bytes - 1), or unsigned over [lo, hi] without one.
struct Mapping {
  uint32_t tag;
  int bytes;
  bool is_signed;
  double lo, hi;
};

constexpr Mapping kMappings[] = {
    {kPlatformHeading, 2, false, 0, 360},
    {kPlatformPitch, 2, true, -20, 20},
    {kPlatformRoll, 2, true, -50, 50},
    {kSensorLatitude, 4, true, -90, 90},
    {kSensorLongitude, 4, true, -180, 180},
    {kSensorTrueAltitude, 2, false, -900, 19000},
    {kSensorHfov, 2, false, 0, 180},
    {kSensorVfov, 2, false, 0, 180},
    {kSensorRelativeAzimuth, 4, false, 0, 360},
    {kSensorRelativeElevation, 4, true, -180, 180},
    {kSensorRelativeRoll, 4, false, 0, 360},
    {kSlantRange, 4, false, 0, 5e6},
    {kFrameCenterLatitude, 4, true, -90, 90},
    {kFrameCenterLongitude, 4, true, -180, 180},
    {kFrameCenterElevation, 2, false, -900, 19000},
    {kSensorEllipsoidHeight, 2, false, -900, 19000},
    {kFrameCenterHae, 2, false, -900, 19000},
    {kPlatformPitchFull, 4, true, -90, 90},
    {kPlatformRollFull, 4, true, -90, 90},
};

const Mapping* FindMapping(uint32_t tag) {
  for (const Mapping& m : kMappings) {
    if (m.tag == tag) return &m;
  }
  return nullptr;
}

const Mapping& MappingOf(uint32_t tag) { return *FindMapping(tag); }

// Largest magnitude of the mapping's integers: 2^(n-1) - 1 (signed) or 2^n - 1 (unsigned).
double IntMax(const Mapping& m) {
  const int bits = 8 * m.bytes;
  return m.is_signed ? std::ldexp(1.0, bits - 1) - 1.0 : std::ldexp(1.0, bits) - 1.0;
}

uint64_t Mask(int bytes) { return bytes >= 8 ? ~uint64_t{0} : (uint64_t{1} << (8 * bytes)) - 1; }

void AppendBigEndian(uint64_t v, int bytes, std::string* out) {
  for (int i = bytes - 1; i >= 0; --i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

uint64_t ReadBigEndian(std::string_view s) {
  uint64_t v = 0;
  for (const char c : s) v = (v << 8) | static_cast<unsigned char>(c);
  return v;
}

void AppendBerLength(uint64_t length, std::string* out) {
  if (length < 128) {
    out->push_back(static_cast<char>(length));
    return;
  }
  int n = 0;
  for (uint64_t l = length; l != 0; l >>= 8) ++n;
  out->push_back(static_cast<char>(0x80 | n));
  AppendBigEndian(length, n, out);
}

// BER-OID: 7 bits per byte, high bit set on every byte but the last.
void AppendBerOid(uint32_t tag, std::string* out) {
  int groups = 1;
  for (uint32_t t = tag >> 7; t != 0; t >>= 7) ++groups;
  for (int g = groups - 1; g >= 0; --g) {
    const uint32_t bits = (tag >> (7 * g)) & 0x7F;
    out->push_back(static_cast<char>(g == 0 ? bits : (bits | 0x80)));
  }
}

void AppendItem(uint32_t tag, std::string_view value, std::string* out) {
  AppendBerOid(tag, out);
  AppendBerLength(value.size(), out);
  out->append(value.data(), value.size());
}

// The item's value bytes for `v`, or nullopt for an unsigned item whose value is NaN or out of
// range (left out of the packet).
std::optional<std::string> EncodeMapped(const Mapping& m, double v) {
  const double max = IntMax(m);
  uint64_t raw = 0;
  if (m.is_signed) {
    if (!std::isfinite(v) || v < m.lo || v > m.hi) {
      raw = uint64_t{1} << (8 * m.bytes - 1);  // -2^(n-1): "out of range" / error
    } else {
      const long long i = std::clamp(std::llround(v * max / m.hi), static_cast<long long>(-max),
                                     static_cast<long long>(max));
      raw = static_cast<uint64_t>(i) & Mask(m.bytes);
    }
  } else {
    if (!std::isfinite(v) || v < m.lo || v > m.hi) return std::nullopt;
    raw = static_cast<uint64_t>(
        std::clamp(std::llround((v - m.lo) * max / (m.hi - m.lo)), 0LL, static_cast<long long>(max)));
  }
  std::string bytes;
  AppendBigEndian(raw, m.bytes, &bytes);
  return bytes;
}

void AppendMapped(uint32_t tag, double v, std::string* out) {
  if (const std::optional<std::string> value = EncodeMapped(MappingOf(tag), v)) {
    AppendItem(tag, *value, out);
  }
}

// A mapped item's value; nullopt for the wrong length or the error value.
std::optional<double> DecodeMapped(const Mapping& m, std::string_view value) {
  if (value.size() != static_cast<size_t>(m.bytes)) return std::nullopt;
  const uint64_t raw = ReadBigEndian(value);
  const double max = IntMax(m);
  if (m.is_signed) {
    const uint64_t sign = uint64_t{1} << (8 * m.bytes - 1);
    if (raw == sign) return std::nullopt;
    // Sign-extend without shifting negative numbers.
    const int64_t i = (raw & sign) ? -static_cast<int64_t>((~raw & Mask(m.bytes)) + 1)
                                   : static_cast<int64_t>(raw);
    return static_cast<double>(i) * m.hi / max;
  }
  return m.lo + static_cast<double>(raw) * (m.hi - m.lo) / max;
}

double AngleOrNaN(double deg, double (*wrap)(double)) {
  return std::isfinite(deg) ? wrap(deg) : kNaN;
}

std::string Hex(char c) {
  const auto b = static_cast<unsigned char>(c);
  return {"0123456789abcdef"[b >> 4], "0123456789abcdef"[b & 0xF]};
}

// Is `s` (shorter than the key) the start of the key?
bool IsKeyPrefix(std::string_view s) {
  return s.size() < kUasLocalSetKey.size() && kUasLocalSetKey.substr(0, s.size()) == s;
}

// Reads a BER length at *pos. kOk, kBadLength or kTruncated (runs past the end of `s`; the length
// itself is checked against the bytes left by the caller).
PacketStatus ReadBerLength(std::string_view s, size_t* pos, uint64_t* length) {
  if (*pos >= s.size()) return PacketStatus::kTruncated;
  const auto first = static_cast<unsigned char>(s[(*pos)++]);
  if (first < 0x80) {
    *length = first;
    return PacketStatus::kOk;
  }
  const size_t n = first & 0x7F;
  if (n == 0 || n > 8) return PacketStatus::kBadLength;  // indefinite form, or > 64 bits
  if (s.size() - *pos < n) return PacketStatus::kTruncated;
  *length = ReadBigEndian(s.substr(*pos, n));
  *pos += n;
  return PacketStatus::kOk;
}

// Reads a BER-OID tag at *pos (at most 4 bytes, tags < 2^28). False when malformed or truncated.
bool ReadBerOid(std::string_view s, size_t* pos, uint32_t* tag) {
  uint32_t t = 0;
  for (int i = 0; i < 4; ++i) {
    if (*pos >= s.size()) return false;
    const auto b = static_cast<unsigned char>(s[(*pos)++]);
    t = (t << 7) | (b & 0x7F);
    if ((b & 0x80) == 0) {
      *tag = t;
      return true;
    }
  }
  return false;
}

// Where the packet at the start of `s` ends: kOk with *header (key + length bytes) and *total
// (header + value), or why it cannot be delimited.
PacketStatus Delimit(std::string_view s, size_t* header, size_t* total, std::string* error) {
  if (s.size() < kUasLocalSetKey.size()) {
    if (IsKeyPrefix(s)) {
      *error = "truncated: " + std::to_string(s.size()) + " bytes, shorter than the 16-byte key";
      return PacketStatus::kTruncated;
    }
    *error = "does not start with the UAS Datalink LS key";
    return PacketStatus::kNotUasLocalSet;
  }
  if (s.substr(0, kUasLocalSetKey.size()) != kUasLocalSetKey) {
    *error = "does not start with the UAS Datalink LS key";
    return PacketStatus::kNotUasLocalSet;
  }
  size_t pos = kUasLocalSetKey.size();
  uint64_t length = 0;
  const PacketStatus st = ReadBerLength(s, &pos, &length);
  if (st == PacketStatus::kBadLength) {
    *error = "bad BER length at byte 16 (first byte 0x" + Hex(s[16]) + ")";
    return st;
  }
  if (st == PacketStatus::kTruncated) {
    *error = "truncated: the BER length at byte 16 runs past the end of the buffer";
    return st;
  }
  if (length > s.size() - pos) {
    *error = "truncated: the BER length says " + std::to_string(length) + " bytes, " +
             std::to_string(s.size() - pos) + " follow it";
    return PacketStatus::kTruncated;
  }
  *header = pos;
  *total = pos + static_cast<size_t>(length);
  return PacketStatus::kOk;
}

// A decoded item: present, and its value unless it held the error value / had the wrong length.
struct Item {
  bool present = false;
  std::optional<double> value;
};

FrameMetadata NaNMetadata() {
  FrameMetadata md;
  md.frame = 0;
  md.precision_time_stamp_us = 0;
  md.platform_heading_deg = md.platform_pitch_deg = md.platform_roll_deg = kNaN;
  md.sensor_latitude_deg = md.sensor_longitude_deg = md.sensor_true_altitude_m = kNaN;
  md.sensor_hfov_deg = md.sensor_vfov_deg = kNaN;
  md.sensor_relative_azimuth_deg = md.sensor_relative_elevation_deg =
      md.sensor_relative_roll_deg = kNaN;
  md.slant_range_m = kNaN;
  md.frame_center_latitude_deg = md.frame_center_longitude_deg = md.frame_center_elevation_m =
      kNaN;
  return md;
}

}  // namespace

uint16_t Checksum(std::string_view bytes) {
  uint16_t bcc = 0;
  for (size_t i = 0; i < bytes.size(); ++i) {
    bcc = static_cast<uint16_t>(bcc + (static_cast<unsigned>(static_cast<unsigned char>(bytes[i]))
                                       << (8 * ((i + 1) % 2))));
  }
  return bcc;
}

std::string EncodePacket(const FrameMetadata& md) {
  if (md.precision_time_stamp_us < 0) {
    throw std::invalid_argument("MISB ST 0601 packet: precision_time_stamp_us is negative (" +
                                std::to_string(md.precision_time_stamp_us) + ")");
  }
  std::string body;
  std::string time;
  AppendBigEndian(static_cast<uint64_t>(md.precision_time_stamp_us), 8, &time);
  AppendItem(kPrecisionTimeStamp, time, &body);
  AppendMapped(kPlatformHeading, AngleOrNaN(md.platform_heading_deg, Wrap360), &body);
  AppendMapped(kPlatformPitch, md.platform_pitch_deg, &body);
  AppendMapped(kPlatformRoll, md.platform_roll_deg, &body);
  AppendMapped(kSensorLatitude, md.sensor_latitude_deg, &body);
  AppendMapped(kSensorLongitude, md.sensor_longitude_deg, &body);
  AppendMapped(kSensorTrueAltitude, md.sensor_true_altitude_m, &body);
  AppendMapped(kSensorHfov, md.sensor_hfov_deg, &body);
  AppendMapped(kSensorVfov, md.sensor_vfov_deg, &body);
  AppendMapped(kSensorRelativeAzimuth, AngleOrNaN(md.sensor_relative_azimuth_deg, Wrap360), &body);
  AppendMapped(kSensorRelativeElevation, AngleOrNaN(md.sensor_relative_elevation_deg, Wrap180),
               &body);
  AppendMapped(kSensorRelativeRoll, AngleOrNaN(md.sensor_relative_roll_deg, Wrap360), &body);
  AppendMapped(kSlantRange, md.slant_range_m, &body);
  AppendMapped(kFrameCenterLatitude, md.frame_center_latitude_deg, &body);
  AppendMapped(kFrameCenterLongitude, md.frame_center_longitude_deg, &body);
  AppendMapped(kFrameCenterElevation, md.frame_center_elevation_m, &body);
  AppendItem(kVersionNumber, std::string(1, static_cast<char>(kVersion)), &body);
  AppendMapped(kSensorEllipsoidHeight, md.sensor_true_altitude_m, &body);
  AppendMapped(kFrameCenterHae, md.frame_center_elevation_m, &body);
  AppendMapped(kPlatformPitchFull, md.platform_pitch_deg, &body);
  AppendMapped(kPlatformRollFull, md.platform_roll_deg, &body);
  body.append("\x01\x02\x00\x00", 4);  // the checksum item, its value filled in below

  std::string packet(kUasLocalSetKey);
  AppendBerLength(body.size(), &packet);
  packet += body;
  const uint16_t bcc = Checksum(std::string_view(packet).substr(0, packet.size() - 2));
  packet[packet.size() - 2] = static_cast<char>(bcc >> 8);
  packet[packet.size() - 1] = static_cast<char>(bcc & 0xFF);
  return packet;
}

const char* ToString(PacketStatus status) {
  switch (status) {
    case PacketStatus::kOk: return "ok";
    case PacketStatus::kNotUasLocalSet: return "not a UAS Datalink LS packet";
    case PacketStatus::kBadLength: return "bad BER length";
    case PacketStatus::kTruncated: return "truncated";
    case PacketStatus::kMissingChecksum: return "missing checksum";
    case PacketStatus::kBadChecksum: return "bad checksum";
    case PacketStatus::kBadItem: return "bad item";
  }
  return "?";
}

bool DecodedPacket::Has(uint32_t tag) const {
  return std::find(tags.begin(), tags.end(), tag) != tags.end();
}

DecodedPacket DecodePacket(std::string_view bytes) {
  DecodedPacket out;
  out.metadata = NaNMetadata();
  size_t header = 0, total = 0;
  out.status = Delimit(bytes, &header, &total, &out.error);
  if (out.status != PacketStatus::kOk) {
    out.size = bytes.size();
    return out;
  }
  out.size = total;
  const std::string_view packet = bytes.substr(0, total);
  auto fail = [&out](PacketStatus status, std::string error) {
    out.status = status;
    out.error = std::move(error);
    out.tags.clear();
    out.unknown_tags.clear();
    out.invalid_tags.clear();
    out.version = -1;
    return out;
  };

  // The checksum is the last item: 01 02 hi lo.
  const size_t value_size = total - header;
  if (value_size < 4 || packet[total - 4] != '\x01' || packet[total - 3] != '\x02') {
    return fail(PacketStatus::kMissingChecksum,
                "missing checksum: the packet does not end with item 1 of length 2");
  }
  const uint16_t stored = static_cast<uint16_t>(ReadBigEndian(packet.substr(total - 2)));
  const uint16_t computed = Checksum(packet.substr(0, total - 2));
  if (stored != computed) {
    return fail(PacketStatus::kBadChecksum, "bad checksum: stored " + std::to_string(stored) +
                                                ", computed " + std::to_string(computed));
  }

  // Walk the items up to the checksum, which they must reach exactly.
  const size_t checksum_at = total - 4;
  std::array<Item, 128> items{};
  size_t pos = header;
  std::optional<int64_t> time;
  const std::string_view region = packet.substr(0, checksum_at);
  while (pos < checksum_at) {
    const size_t item_at = pos;
    uint32_t tag = 0;
    if (!ReadBerOid(region, &pos, &tag)) {
      return fail(PacketStatus::kBadItem,
                  "bad item at byte " + std::to_string(item_at) + ": malformed BER-OID tag");
    }
    uint64_t length = 0;
    const PacketStatus st = ReadBerLength(region, &pos, &length);
    if (st != PacketStatus::kOk || length > checksum_at - pos) {
      return fail(PacketStatus::kBadItem, "bad item at byte " + std::to_string(item_at) +
                                              " (tag " + std::to_string(tag) +
                                              "): its BER length is malformed or runs past the checksum");
    }
    const std::string_view value = packet.substr(pos, static_cast<size_t>(length));
    pos += static_cast<size_t>(length);
    out.tags.push_back(tag);

    if (tag == kChecksum) {
      return fail(PacketStatus::kBadItem,
                  "bad item at byte " + std::to_string(item_at) + ": a checksum before the last item");
    }
    if (tag == kPrecisionTimeStamp) {
      const uint64_t t = value.size() == 8 ? ReadBigEndian(value) : ~uint64_t{0};
      if (value.size() == 8 && t <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
        time = static_cast<int64_t>(t);
      } else {
        time.reset();
        out.invalid_tags.push_back(tag);
      }
    } else if (tag == kVersionNumber) {
      if (value.size() == 1) {
        out.version = static_cast<unsigned char>(value[0]);
      } else {
        out.version = -1;
        out.invalid_tags.push_back(tag);
      }
    } else if (const Mapping* m = FindMapping(tag)) {
      Item& item = items[tag];
      item.present = true;
      item.value = DecodeMapped(*m, value);
      if (!item.value) out.invalid_tags.push_back(tag);
    } else {
      out.unknown_tags.push_back(tag);
    }
  }
  out.tags.push_back(kChecksum);

  auto get = [&items](uint32_t tag) { return items[tag].value.value_or(kNaN); };
  auto first_of = [&items](uint32_t preferred, uint32_t fallback) {
    if (items[preferred].value) return *items[preferred].value;
    return items[fallback].value.value_or(kNaN);
  };
  FrameMetadata& md = out.metadata;
  md.precision_time_stamp_us = time.value_or(0);
  md.platform_heading_deg = AngleOrNaN(get(kPlatformHeading), Wrap360);
  md.platform_pitch_deg = first_of(kPlatformPitchFull, kPlatformPitch);
  md.platform_roll_deg = first_of(kPlatformRollFull, kPlatformRoll);
  md.sensor_latitude_deg = get(kSensorLatitude);
  md.sensor_longitude_deg = get(kSensorLongitude);
  md.sensor_true_altitude_m = first_of(kSensorEllipsoidHeight, kSensorTrueAltitude);
  md.sensor_hfov_deg = get(kSensorHfov);
  md.sensor_vfov_deg = get(kSensorVfov);
  md.sensor_relative_azimuth_deg = AngleOrNaN(get(kSensorRelativeAzimuth), Wrap360);
  md.sensor_relative_elevation_deg = get(kSensorRelativeElevation);
  md.sensor_relative_roll_deg = AngleOrNaN(get(kSensorRelativeRoll), Wrap180);
  md.slant_range_m = get(kSlantRange);
  md.frame_center_latitude_deg = get(kFrameCenterLatitude);
  md.frame_center_longitude_deg = get(kFrameCenterLongitude);
  md.frame_center_elevation_m = first_of(kFrameCenterHae, kFrameCenterElevation);
  out.status = PacketStatus::kOk;
  out.error.clear();
  return out;
}

std::vector<PacketSlice> SplitPackets(std::string_view stream) {
  std::vector<PacketSlice> slices;
  // The next key at or after `from`, or the end of the stream.
  auto next_key = [stream](size_t from) {
    const size_t k = stream.find(kUasLocalSetKey, from);
    return k == std::string_view::npos ? stream.size() : k;
  };
  size_t pos = 0;
  while (pos < stream.size()) {
    const std::string_view rest = stream.substr(pos);
    size_t header = 0, total = 0;
    std::string error;
    const PacketStatus st = Delimit(rest, &header, &total, &error);
    size_t end = 0;
    if (st == PacketStatus::kOk) {
      end = pos + total;
    } else if (st == PacketStatus::kNotUasLocalSet) {
      end = next_key(pos);
    } else {
      end = next_key(pos + 1);
    }
    end = std::max(end, pos + 1);  // always progress
    slices.push_back({pos, stream.substr(pos, end - pos), st});
    pos = end;
  }
  return slices;
}

std::vector<DecodedPacket> DecodeStream(std::string_view stream, int* failed) {
  std::vector<DecodedPacket> packets;
  int bad = 0;
  for (const PacketSlice& slice : SplitPackets(stream)) {
    DecodedPacket p;
    if (slice.status == PacketStatus::kOk) {
      p = DecodePacket(slice.bytes);
    } else {
      p.metadata = NaNMetadata();
      p.status = slice.status;
      p.size = slice.bytes.size();
      size_t header = 0, total = 0;
      Delimit(slice.bytes, &header, &total, &p.error);
      if (slice.status == PacketStatus::kNotUasLocalSet) {
        p.error = std::to_string(slice.bytes.size()) +
                  " bytes skipped: they do not start with the UAS Datalink LS key";
      }
    }
    p.offset = slice.offset;
    if (!p.error.empty()) p.error = "at byte " + std::to_string(slice.offset) + ": " + p.error;
    if (!p.ok()) ++bad;
    packets.push_back(std::move(p));
  }
  if (failed) *failed = bad;
  return packets;
}

}  // namespace skytrack::geometry::misb0601
