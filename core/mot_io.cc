#include "core/mot_io.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "core/file_io.h"

namespace skytrack {

std::string Trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> SplitFields(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == sep) {
      out.push_back(Trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(Trim(cur));
  return out;
}

namespace {

std::ifstream OpenIn(const std::string& path) {
  CheckReadableFile(path);  // a folder opens as an empty stream: refuse it by name
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open file for reading");
  return in;
}



// A UTF-8 byte order mark (EF BB BF) at the start of a file, as some Windows editors write it:
// dropped from the first line, as the YAML reader drops it from a scenario.
void DropByteOrderMark(std::string* first_line) {
  if (first_line->rfind("\xEF\xBB\xBF", 0) == 0) first_line->erase(0, 3);
}

// The number of comma-separated fields of `line`, counted before splitting it: a row of millions
// of commas is refused by its count, never split into millions of strings first.
size_t CountFields(const std::string& line) {
  return static_cast<size_t>(std::count(line.begin(), line.end(), ',')) + 1;
}

struct LineContext {
  const std::string& file;
  int line;
};

double ParseDouble(const LineContext& ctx, const std::string& field, const std::string& text) {
  if (text.empty()) throw InputError({ctx.file, ctx.line, 0}, field, "\"\"", "must be a number");
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE)
    throw InputError({ctx.file, ctx.line, 0}, field, text, "must be a number");
  if (!std::isfinite(v)) throw InputError({ctx.file, ctx.line, 0}, field, text, "must be finite");
  return v;
}

// An integer in [lo, hi], range-checked as a double before the conversion (an out-of-range
// float-to-integer cast is undefined behaviour). Accepts "12", "12.0" and "1.2e1".
int64_t ParseInteger(const LineContext& ctx, const std::string& field, const std::string& text,
                     double lo, double hi, const char* range_rule) {
  const double v = ParseDouble(ctx, field, text);
  if (v != std::floor(v)) throw InputError({ctx.file, ctx.line, 0}, field, text, "must be an integer");
  if (v < lo || v > hi) throw InputError({ctx.file, ctx.line, 0}, field, text, range_rule);
  return static_cast<int64_t>(v);
}

int ParseInt(const LineContext& ctx, const std::string& field, const std::string& text) {
  return static_cast<int>(ParseInteger(ctx, field, text, -2e9, 2e9,
                                       "must be an integer in [-2000000000, 2000000000]"));
}

// A line read by std::getline that hit the end of the input before its newline: the file was
// cut part-way (every row of a MOTChallenge text file ends with a newline).
void CheckLineEnded(std::istream& in, const std::string& line, const std::string& name, int line_no) {
  if (in.eof() && !Trim(line).empty())
    throw InputError({name, line_no, 0}, "line", "",
                     "last line has no newline: the file looks cut part-way (every row must end "
                     "with a newline)");
}

// Common part of every MOT row: frame, id, box. Validates column count and value ranges.
template <typename Fn>
void ForEachRow(std::istream& in, const std::string& name, size_t min_cols, size_t max_cols, Fn fn) {
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) DropByteOrderMark(&line);
    if (Trim(line).empty()) continue;
    CheckLineEnded(in, line, name, line_no);
    const size_t cols = CountFields(line);
    if (cols < min_cols || cols > max_cols) {
      std::ostringstream rule;
      rule << "expected " << min_cols;
      if (max_cols != min_cols) rule << " to " << max_cols;
      rule << " comma-separated columns";
      throw InputError({name, line_no, 0}, "columns", std::to_string(cols), rule.str());
    }
    auto f = SplitFields(line, ',');
    LineContext ctx{name, line_no};
    int frame = ParseInt(ctx, "frame", f[0]);
    if (frame < 1) throw InputError({name, line_no, 0}, "frame", f[0], "must be >= 1");
    int id = ParseInt(ctx, "id", f[1]);
    BoundingBox b;
    b.x_px = ParseDouble(ctx, "x", f[2]);
    b.y_px = ParseDouble(ctx, "y", f[3]);
    b.w_px = ParseDouble(ctx, "w", f[4]);
    b.h_px = ParseDouble(ctx, "h", f[5]);
    if (b.w_px < 0) throw InputError({name, line_no, 0}, "w", f[4], "width must be >= 0");
    if (b.h_px < 0) throw InputError({name, line_no, 0}, "h", f[5], "height must be >= 0");
    fn(ctx, f, frame, id, b);
  }
}

}  // namespace

std::string FormatNumber(double v) {
  if (std::isnan(v)) return "nan";  // undefined metadata (no ground under the image centre)
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  char buf[64];
  for (int prec = 6; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::vector<GroundTruthBox> ParseGroundTruth(std::istream& in, const std::string& name) {
  std::vector<GroundTruthBox> rows;
  ForEachRow(in, name, 9, 10, [&](const LineContext& ctx, const std::vector<std::string>& f, int frame,
                                  int id, const BoundingBox& b) {
    GroundTruthBox g;
    g.frame = frame;
    g.id = id;
    g.box = b;
    g.consider = ParseDouble(ctx, "consider", f[6]) != 0;
    if (f.size() == 10) {
      // MOT15 layout: columns 8-10 are world coordinates (or -1), not class and visibility.
      g.class_id = 1;
      g.visibility = 1.0;
    } else {
      g.class_id = ParseInt(ctx, "class", f[7]);
      g.visibility = ParseDouble(ctx, "visibility", f[8]);
    }
    rows.push_back(g);
  });
  return rows;
}

std::vector<Detection> ParseDetections(std::istream& in, const std::string& name) {
  std::vector<Detection> rows;
  ForEachRow(in, name, 7, 10, [&](const LineContext& ctx, const std::vector<std::string>& f, int frame,
                                  int, const BoundingBox& b) {
    Detection d;
    d.frame = frame;
    d.box = b;
    d.score = ParseDouble(ctx, "score", f[6]);
    d.class_id = f.size() >= 8 ? ParseInt(ctx, "class", f[7]) : 1;
    if (d.class_id < 1) d.class_id = 1;  // MOT15 det files put -1 here
    rows.push_back(d);
  });
  return rows;
}

std::vector<TrackBox> ParseTracks(std::istream& in, const std::string& name) {
  std::vector<TrackBox> rows;
  ForEachRow(in, name, 6, 10, [&](const LineContext& ctx, const std::vector<std::string>& f, int frame,
                                  int id, const BoundingBox& b) {
    TrackBox t;
    t.frame = frame;
    t.id = id;
    t.box = b;
    t.confidence = f.size() >= 7 ? ParseDouble(ctx, "conf", f[6]) : 1.0;
    // Column 8 is the class where it is a whole number >= 1 (TrackEval reads the class there);
    // anything else (-1, a MOT15 world coordinate) means no class.
    if (f.size() >= 8) {
      const double c = ParseDouble(ctx, "class", f[7]);
      if (c >= 1 && c <= 1e6 && c == std::floor(c)) t.class_id = static_cast<int>(c);
    }
    rows.push_back(t);
  });
  return rows;
}

std::vector<GroundTruthBox> ReadGroundTruth(const std::string& path) {
  auto in = OpenIn(path);
  return ParseGroundTruth(in, path);
}
std::vector<Detection> ReadDetections(const std::string& path) {
  auto in = OpenIn(path);
  return ParseDetections(in, path);
}
std::vector<TrackBox> ReadTracks(const std::string& path) {
  auto in = OpenIn(path);
  return ParseTracks(in, path);
}

namespace {
void WriteBox(std::ostream& out, const BoundingBox& b) {
  out << FormatNumber(b.x_px) << ',' << FormatNumber(b.y_px) << ',' << FormatNumber(b.w_px) << ','
      << FormatNumber(b.h_px);
}
}  // namespace

void WriteGroundTruth(std::ostream& out, const std::vector<GroundTruthBox>& rows) {
  for (const auto& g : rows) {
    out << g.frame << ',' << g.id << ',';
    WriteBox(out, g.box);
    out << ',' << (g.consider ? 1 : 0) << ',' << g.class_id << ',' << FormatNumber(g.visibility) << '\n';
  }
}
void WriteDetections(std::ostream& out, const std::vector<Detection>& rows) {
  for (const auto& d : rows) {
    out << d.frame << ",-1,";
    WriteBox(out, d.box);
    out << ',' << FormatNumber(d.score) << ',' << d.class_id << ",-1,-1\n";
  }
}
void WriteTracks(std::ostream& out, const std::vector<TrackBox>& rows) {
  for (const auto& t : rows) {
    out << t.frame << ',' << t.id << ',';
    WriteBox(out, t.box);
    out << ',' << FormatNumber(t.confidence) << ',' << (t.class_id >= 1 ? t.class_id : -1) << ",-1,-1\n";
  }
}
void WriteGroundTruth(const std::string& path, const std::vector<GroundTruthBox>& rows) {
  std::ostringstream out;
  WriteGroundTruth(out, rows);
  WriteFileAtomically(path, out.str());
}
void WriteDetections(const std::string& path, const std::vector<Detection>& rows) {
  std::ostringstream out;
  WriteDetections(out, rows);
  WriteFileAtomically(path, out.str());
}
void WriteTracks(const std::string& path, const std::vector<TrackBox>& rows) {
  std::ostringstream out;
  WriteTracks(out, rows);
  WriteFileAtomically(path, out.str());
}

SequenceInfo ReadSequenceInfo(const std::string& path) {
  auto in = OpenIn(path);
  std::map<std::string, std::pair<std::string, int>> kv;
  std::string line;
  int line_no = 0;
  bool in_section = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) DropByteOrderMark(&line);
    std::string t = Trim(line);
    if (t.empty() || t[0] == ';' || t[0] == '#') continue;
    if (t.front() == '[') {
      in_section = (t == "[Sequence]");
      continue;
    }
    if (!in_section) continue;
    size_t eq = t.find('=');
    if (eq == std::string::npos)
      throw InputError({path, line_no, 0}, "line", t, "expected key=value");
    const std::string key = Trim(t.substr(0, eq)), value = Trim(t.substr(eq + 1));
    const auto [it, first] = kv.emplace(key, std::make_pair(value, line_no));
    if (!first)
      throw InputError({path, line_no, 0}, key, value,
                       "key given twice in [Sequence] (first on line " +
                           std::to_string(it->second.second) + ")");
  }
  SequenceInfo info;
  auto get = [&](const char* key, bool required) -> const std::pair<std::string, int>* {
    auto it = kv.find(key);
    if (it == kv.end()) {
      if (required) throw InputError({path, 0, 0}, key, "", "required key missing from [Sequence]");
      return nullptr;
    }
    return &it->second;
  };
  auto num = [&](const char* key, bool required, double fallback) {
    auto* v = get(key, required);
    if (!v) return fallback;
    LineContext ctx{path, v->second};
    return ParseDouble(ctx, key, v->first);
  };
  auto integer = [&](const char* key, bool required, double hi, const std::string& rule) -> int {
    auto* v = get(key, required);
    if (!v) return 0;
    LineContext ctx{path, v->second};
    return static_cast<int>(ParseInteger(ctx, key, v->first, 0, hi, rule.c_str()));
  };
  if (auto* v = get("name", false)) info.name = v->first;
  info.frame_rate_hz = num("frameRate", true, 0);
  info.length_frames = integer("seqLength", true, kMaxSequenceFrames,
                               "must be an integer in [0, " + std::to_string(kMaxSequenceFrames) +
                                   "] (frames; kMaxSequenceFrames of core/mot_io.h)");
  const std::string size_rule =
      "must be an integer in [0, " + std::to_string(kMaxImageSidePx) + "] (pixels)";
  info.image_width_px = integer("imWidth", false, kMaxImageSidePx, size_rule);
  info.image_height_px = integer("imHeight", false, kMaxImageSidePx, size_rule);
  if (auto* v = get("imDir", false)) info.image_dir = v->first;
  if (auto* v = get("imExt", false)) info.image_ext = v->first;
  if (info.frame_rate_hz <= 0)
    throw InputError({path, kv["frameRate"].second, 0}, "frameRate", kv["frameRate"].first, "must be > 0");
  return info;
}

void WriteSequenceInfo(const std::string& path, const SequenceInfo& info) {
  std::ostringstream out;
  out << "[Sequence]\n"
      << "name=" << info.name << '\n'
      << "imDir=" << info.image_dir << '\n'
      << "frameRate=" << FormatNumber(info.frame_rate_hz) << '\n'
      << "seqLength=" << info.length_frames << '\n'
      << "imWidth=" << info.image_width_px << '\n'
      << "imHeight=" << info.image_height_px << '\n'
      << "imExt=" << info.image_ext << '\n';
  WriteFileAtomically(path, out.str());
}

namespace {
// Field table for metadata.csv, in column order, with each value's physical range
// (docs/sequence.md "metadata.csv"): a value outside it is an error, never a camera put
// somewhere impossible.
struct MetaField {
  const char* name;
  double FrameMetadata::*member;
  double lo, hi;
  bool open;  // (lo, hi): the ends themselves are out of range (fields of view)
  const char* rule;
  // The value is undefined in a frame whose optical axis misses the ground (it looks above the
  // horizon): written and read as "nan" (core/types.h FrameMetadata).
  bool nan_when_no_ground = false;
};
constexpr const char* kLatitudeRule = "must be in [-90, 90] (degrees of latitude, WGS-84)";
constexpr const char* kLongitudeRule = "must be in [-180, 180] (degrees of longitude, WGS-84)";
constexpr const char* kAltitudeRule =
    "must be in [-1000, 100000] (metres above the WGS-84 ellipsoid)";
constexpr const char* kFullTurnRule = "must be in [-360, 360] (degrees)";
constexpr const char* kHalfTurnRule = "must be in [-180, 180] (degrees)";
constexpr const char* kFovRule = "must be in (0, 180) (degrees of field of view)";
const MetaField kMetaFields[] = {
    {"platform_heading_deg", &FrameMetadata::platform_heading_deg, -360, 360, false, kFullTurnRule},
    {"platform_pitch_deg", &FrameMetadata::platform_pitch_deg, -90, 90, false,
     "must be in [-90, 90] (degrees)"},
    {"platform_roll_deg", &FrameMetadata::platform_roll_deg, -180, 180, false, kHalfTurnRule},
    {"sensor_latitude_deg", &FrameMetadata::sensor_latitude_deg, -90, 90, false, kLatitudeRule},
    {"sensor_longitude_deg", &FrameMetadata::sensor_longitude_deg, -180, 180, false,
     kLongitudeRule},
    {"sensor_true_altitude_m", &FrameMetadata::sensor_true_altitude_m, -1000, 100000, false,
     kAltitudeRule},
    {"sensor_hfov_deg", &FrameMetadata::sensor_hfov_deg, 0, 180, true, kFovRule},
    {"sensor_vfov_deg", &FrameMetadata::sensor_vfov_deg, 0, 180, true, kFovRule},
    {"sensor_relative_azimuth_deg", &FrameMetadata::sensor_relative_azimuth_deg, -360, 360, false,
     kFullTurnRule},
    {"sensor_relative_elevation_deg", &FrameMetadata::sensor_relative_elevation_deg, -180, 180,
     false, kHalfTurnRule},
    {"sensor_relative_roll_deg", &FrameMetadata::sensor_relative_roll_deg, -360, 360, false,
     kFullTurnRule},
    {"slant_range_m", &FrameMetadata::slant_range_m, 0, 1e7, false,
     "must be in [0, 10000000] (metres)", true},
    {"frame_center_latitude_deg", &FrameMetadata::frame_center_latitude_deg, -90, 90, false,
     kLatitudeRule, true},
    {"frame_center_longitude_deg", &FrameMetadata::frame_center_longitude_deg, -180, 180, false,
     kLongitudeRule, true},
    {"frame_center_elevation_m", &FrameMetadata::frame_center_elevation_m, -1000, 100000, false,
     kAltitudeRule, true},
};
}  // namespace

std::string MetadataHeader() {
  std::string h = "frame,precision_time_stamp_us";
  for (const auto& f : kMetaFields) {
    h += ',';
    h += f.name;
  }
  return h;
}

void WriteMetadata(const std::string& path, const std::vector<FrameMetadata>& rows) {
  std::ostringstream out;
  out << MetadataHeader() << '\n';
  for (const auto& m : rows) {
    out << m.frame << ',' << m.precision_time_stamp_us;
    for (const auto& f : kMetaFields) out << ',' << FormatNumber(m.*(f.member));
    out << '\n';
  }
  WriteFileAtomically(path, out.str());
}

bool IsFrameWithoutMetadata(const FrameMetadata& m) {
  return std::isnan(m.sensor_latitude_deg) && std::isnan(m.sensor_longitude_deg) &&
         std::isnan(m.sensor_hfov_deg);
}

FrameMetadata FrameWithoutMetadata(int frame) {
  FrameMetadata m;
  m.frame = frame;
  for (const MetaField& field : kMetaFields) m.*(field.member) = std::numeric_limits<double>::quiet_NaN();
  return m;
}

std::vector<FrameMetadata> ReadMetadata(const std::string& path) {
  auto in = OpenIn(path);
  std::string line;
  if (!std::getline(in, line)) throw InputError({path, 1, 0}, "header", "", "file is empty; expected a header row");
  DropByteOrderMark(&line);
  CheckLineEnded(in, line, path, 1);
  std::string expected = MetadataHeader();
  if (Trim(line) != expected)
    throw InputError({path, 1, 0}, "header", Trim(line), "expected columns " + expected);
  auto header = SplitFields(line, ',');
  std::vector<FrameMetadata> rows;
  int line_no = 1;
  const size_t ncols = header.size();
  while (std::getline(in, line)) {
    ++line_no;
    if (Trim(line).empty()) continue;
    CheckLineEnded(in, line, path, line_no);
    if (CountFields(line) != ncols)
      throw InputError({path, line_no, 0}, "columns", std::to_string(CountFields(line)),
                       "expected " + std::to_string(ncols) + " comma-separated columns");
    auto f = SplitFields(line, ',');
    LineContext ctx{path, line_no};
    FrameMetadata m;
    m.frame = ParseInt(ctx, "frame", f[0]);
    if (m.frame < 1) throw InputError({path, line_no, 0}, "frame", f[0], "must be >= 1");
    // Microseconds since 1970 (MISB ST 0603); +-2^53 keeps every value exact in a double.
    m.precision_time_stamp_us =
        ParseInteger(ctx, "precision_time_stamp_us", f[1], -9007199254740992.0, 9007199254740992.0,
                     "must be an integer in [-9007199254740992, 9007199254740992] (microseconds)");
    // A frame without metadata (an imported recording with no KLV packet near it): every
    // field "nan" (IsFrameWithoutMetadata; the tracker sees no metadata on that frame).
    bool all_nan = true;
    for (size_t i = 0; i < std::size(kMetaFields); ++i) all_nan = all_nan && f[i + 2] == "nan";
    if (all_nan) {
      const int64_t time_stamp_us = m.precision_time_stamp_us;
      m = FrameWithoutMetadata(m.frame);
      m.precision_time_stamp_us = time_stamp_us;
      rows.push_back(m);
      continue;
    }
    for (size_t i = 0; i < std::size(kMetaFields); ++i) {
      const MetaField& field = kMetaFields[i];
      const std::string& text = f[i + 2];
      if (field.nan_when_no_ground && text == "nan") {
        m.*(field.member) = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      const double v = ParseDouble(ctx, field.name, text);
      if (v < field.lo || v > field.hi || (field.open && (v == field.lo || v == field.hi)))
        throw InputError({path, line_no, 0}, field.name, text, field.rule);
      m.*(field.member) = v;
    }
    rows.push_back(m);
  }
  return rows;
}

namespace {

bool IsParamKey(const std::string& k) {
  if (k.empty()) return false;
  for (char c : k)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

bool IsParamValue(const std::string& v) {
  if (v.empty()) return false;
  for (char c : v)
    if (c == ',' || c == ';' || c == '=' || c == ' ' || c == '\t' || c == '\r' || c == '\n')
      return false;
  return true;
}

}  // namespace

std::string EventsHeader() { return "kind,first_frame,last_frame,entities,params"; }

void WriteEvents(std::ostream& out, const std::vector<EventRecord>& rows) {
  out << EventsHeader() << '\n';
  for (const auto& r : rows) {
    if (r.first_frame < 1 || r.last_frame < r.first_frame)
      throw std::invalid_argument("WriteEvents: bad frame range " + std::to_string(r.first_frame) +
                                  ".." + std::to_string(r.last_frame));
    out << ToString(r.kind) << ',' << r.first_frame << ',' << r.last_frame << ',';
    for (size_t i = 0; i < r.entities.size(); ++i) {
      if (r.entities[i] < 1 || (i > 0 && r.entities[i] <= r.entities[i - 1]))
        throw std::invalid_argument("WriteEvents: entity ids must be >= 1 and increasing");
      out << (i ? ";" : "") << r.entities[i];
    }
    out << ',';
    for (size_t i = 0; i < r.params.size(); ++i) {
      const auto& [key, value] = r.params[i];
      if (!IsParamKey(key) || !IsParamValue(value))
        throw std::invalid_argument("WriteEvents: bad parameter '" + key + "=" + value + "'");
      out << (i ? ";" : "") << key << '=' << value;
    }
    out << '\n';
  }
}

void WriteEvents(const std::string& path, const std::vector<EventRecord>& rows) {
  std::ostringstream out;
  WriteEvents(out, rows);
  WriteFileAtomically(path, out.str());
}

std::vector<EventRecord> ParseEvents(std::istream& in, const std::string& name) {
  std::string line;
  if (!std::getline(in, line))
    throw InputError({name, 1, 0}, "header", "", "file is empty; expected a header row");
  DropByteOrderMark(&line);
  CheckLineEnded(in, line, name, 1);
  if (Trim(line) != EventsHeader())
    throw InputError({name, 1, 0}, "header", Trim(line), "expected columns " + EventsHeader());
  std::vector<EventRecord> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (Trim(line).empty()) continue;
    CheckLineEnded(in, line, name, line_no);
    const SourceLocation at{name, line_no, 0};
    if (CountFields(line) != 5)
      throw InputError(at, "columns", std::to_string(CountFields(line)),
                       "expected 5 comma-separated columns");
    const auto f = SplitFields(line, ',');
    const LineContext ctx{name, line_no};
    EventRecord r;
    if (!FromString(f[0], &r.kind))
      throw InputError(at, "kind", f[0],
                       "must be one of detection_gap, illumination, motion_blur, sensor_noise, "
                       "zoom, gimbal_slew, occlusion, out_of_view, overlap, stop, platform_turn");
    r.first_frame = ParseInt(ctx, "first_frame", f[1]);
    if (r.first_frame < 1) throw InputError(at, "first_frame", f[1], "must be >= 1");
    r.last_frame = ParseInt(ctx, "last_frame", f[2]);
    if (r.last_frame < r.first_frame)
      throw InputError(at, "last_frame", f[2], "must be >= first_frame (" + f[1] + ")");
    if (!f[3].empty())
      for (const std::string& id : SplitFields(f[3], ';')) {
        const int v = ParseInt(ctx, "entities", id);
        if (v < 1) throw InputError(at, "entities", id, "gt ids are >= 1");
        if (!r.entities.empty() && v <= r.entities.back())
          throw InputError(at, "entities", f[3], "ids must be increasing, each once");
        r.entities.push_back(v);
      }
    if (!f[4].empty())
      for (const std::string& kv : SplitFields(f[4], ';')) {
        const size_t eq = kv.find('=');
        const std::string key = eq == std::string::npos ? kv : kv.substr(0, eq);
        const std::string value = eq == std::string::npos ? "" : kv.substr(eq + 1);
        if (eq == std::string::npos || !IsParamKey(key) || !IsParamValue(value))
          throw InputError(at, "params", kv,
                           "must be key=value (key of a-z, 0-9, '_'; value non-empty, without "
                           "',', ';', '=' or spaces)");
        for (const auto& p : r.params)
          if (p.first == key) throw InputError(at, "params", kv, "key given twice");
        r.params.emplace_back(key, value);
      }
    rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<EventRecord> ReadEvents(const std::string& path) {
  auto in = OpenIn(path);
  return ParseEvents(in, path);
}

}  // namespace skytrack
