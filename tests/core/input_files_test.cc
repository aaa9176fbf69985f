// What an input path may name (core/file_io.h CheckInputFileType, the rule of every reader), and
// the hostile inputs of the MOTChallenge readers: a byte order mark, a repeated seqinfo.ini key,
// metadata.csv values outside their physical range, NUL bytes.
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "core/yaml.h"
#include "tests/common/error_of.h"

namespace skytrack {
namespace {
namespace fs = std::filesystem;
using skytrack::testing::ErrorOf;

fs::path Fresh(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("skytrack_core_input_files_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

fs::path Write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// Every reader of a path, by name.
const std::vector<std::pair<std::string, std::function<void(const std::string&)>>>& Readers() {
  static const std::vector<std::pair<std::string, std::function<void(const std::string&)>>> r = {
      {"CheckReadableFile", [](const std::string& p) { CheckReadableFile(p); }},
      {"ReadGroundTruth", [](const std::string& p) { ReadGroundTruth(p); }},
      {"ReadDetections", [](const std::string& p) { ReadDetections(p); }},
      {"ReadTracks", [](const std::string& p) { ReadTracks(p); }},
      {"ReadSequenceInfo", [](const std::string& p) { ReadSequenceInfo(p); }},
      {"ReadMetadata", [](const std::string& p) { ReadMetadata(p); }},
      {"ReadEvents", [](const std::string& p) { ReadEvents(p); }},
      {"ReadFileBounded", [](const std::string& p) {
         std::string text;
         yaml::ReadFileBounded(p, 1024, &text);
       }},
  };
  return r;
}

// A FIFO without a writer would block every open: each reader refuses it by its type, at once.
TEST(InputFiles, ANamedFifoIsRefusedByEveryReaderWithoutBlocking) {
  const fs::path fifo = Fresh("fifo") / "det.txt";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string expected =
      fifo.string() + ": error: cannot read: is a FIFO (named pipe), not a regular file (a pipe is "
                      "read only when given as <(...) or /dev/stdin)";
  for (const auto& [name, read] : Readers())
    EXPECT_EQ(ErrorOf([&] { read(fifo.string()); }), expected) << name;
  EXPECT_EQ(ErrorOf([&] { CheckInputFileType(fifo.string()); }), expected);
  // Through a symbolic link it is the same FIFO.
  const fs::path link = fifo.parent_path() / "link.txt";
  fs::create_symlink(fifo, link);
  EXPECT_NE(ErrorOf([&] { ReadDetections(link.string()); }).find(": error: cannot read: is a FIFO"),
            std::string::npos);
}

TEST(InputFiles, DevicesAndSocketsAreRefusedByType) {
  for (const char* dev : {"/dev/zero", "/dev/null"}) {
    if (!fs::exists(dev)) continue;
    for (const auto& [name, read] : Readers())
      EXPECT_EQ(ErrorOf([&] { read(dev); }),
                std::string(dev) + ": error: cannot read: is a character device, not a regular file")
          << name << " " << dev;
  }
  const fs::path sock = Fresh("socket") / "s.txt";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(sock.string().size(), sizeof addr.sun_path);
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", sock.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  EXPECT_EQ(ErrorOf([&] { ReadTracks(sock.string()); }),
            sock.string() + ": error: cannot read: is a socket, not a regular file");
  ::close(fd);
}

TEST(InputFiles, AFolderIsRefusedByEveryReaderTheSameWay) {
  const fs::path dir = Fresh("folder");
  for (const auto& [name, read] : Readers())
    EXPECT_EQ(ErrorOf([&] { read(dir.string()); }),
              dir.string() + ": error: cannot read: is a directory (expected a file)")
        << name;
}

// An anonymous pipe already open in the process, as `<(...)` gives it (/dev/fd/N): read whole.
TEST(InputFiles, APipeGivenAsDevFdIsRead) {
  for (const std::string& prefix : {std::string("/dev/fd/"), std::string("/proc/self/fd/")}) {
    if (!fs::exists(prefix)) continue;
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const std::string rows = "1,-1,10,20,30,40,0.9\n2,-1,11,21,30,40,0.8\n";
    ASSERT_EQ(::write(fds[1], rows.data(), rows.size()), static_cast<ssize_t>(rows.size()));
    ::close(fds[1]);  // the writer is done: the reader sees the end of the file
    const std::string path = prefix + std::to_string(fds[0]);
    EXPECT_EQ(ErrorOf([&] { CheckInputFileType(path); }), "") << path;
    const auto dets = ReadDetections(path);
    EXPECT_EQ(dets.size(), 2u) << path;
    ::close(fds[0]);
  }
  // The YAML reader too (a scenario as <(...)).
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const std::string yaml = "name: x\n";
  ASSERT_EQ(::write(fds[1], yaml.data(), yaml.size()), static_cast<ssize_t>(yaml.size()));
  ::close(fds[1]);
  std::string text;
  EXPECT_TRUE(yaml::ReadFileBounded("/dev/fd/" + std::to_string(fds[0]), 1024, &text));
  EXPECT_EQ(text, yaml);
  ::close(fds[0]);
}

TEST(InputFiles, AMissingFileIsLeftToTheCaller) {
  const fs::path none = Fresh("missing") / "none.txt";
  EXPECT_EQ(ErrorOf([&] { CheckInputFileType(none.string()); }), "");
  EXPECT_EQ(ErrorOf([&] { ReadTracks(none.string()); }),
            none.string() + ": error: cannot open file for reading");
}

constexpr const char* kBom = "\xEF\xBB\xBF";

// A metadata row: every column valid, `column` (a header name) set to `value`.
std::string MetadataRow(int frame, const std::string& column = "", const std::string& value = "") {
  const std::vector<std::pair<std::string, std::string>> valid = {
      {"platform_heading_deg", "162"},         {"platform_pitch_deg", "0"},
      {"platform_roll_deg", "-8"},             {"sensor_latitude_deg", "51.07"},
      {"sensor_longitude_deg", "-1.8"},        {"sensor_true_altitude_m", "320"},
      {"sensor_hfov_deg", "10"},               {"sensor_vfov_deg", "5.6"},
      {"sensor_relative_azimuth_deg", "275"},  {"sensor_relative_elevation_deg", "-14"},
      {"sensor_relative_roll_deg", "-0.004"},  {"slant_range_m", "533"},
      {"frame_center_latitude_deg", "51.075"}, {"frame_center_longitude_deg", "-1.795"},
      {"frame_center_elevation_m", "120"}};
  std::string row = std::to_string(frame) + ",1704067200000000";
  for (const auto& [name, v] : valid) row += "," + (name == column ? value : v);
  return row + "\n";
}

TEST(InputFiles, AByteOrderMarkIsAcceptedByEveryTextReader) {
  const fs::path dir = Fresh("bom");
  EXPECT_EQ(ReadGroundTruth(Write(dir / "gt.txt", kBom + std::string("1,1,0,0,10,10,1,1,1\n")).string())
                .size(),
            1u);
  const auto dets = ReadDetections(Write(dir / "det.txt", kBom + std::string("3,-1,1,2,3,4,0.5\n")).string());
  ASSERT_EQ(dets.size(), 1u);
  EXPECT_EQ(dets[0].frame, 3);
  EXPECT_EQ(ReadTracks(Write(dir / "t.txt", kBom + std::string("1,7,0,0,10,10\n")).string()).size(), 1u);
  const SequenceInfo info = ReadSequenceInfo(
      Write(dir / "seqinfo.ini",
            kBom + std::string("[Sequence]\nname=s\nframeRate=30\nseqLength=10\nimWidth=64\nimHeight=48\n"))
          .string());
  EXPECT_EQ(info.length_frames, 10);
  EXPECT_EQ(ReadMetadata(Write(dir / "metadata.csv", kBom + MetadataHeader() + "\n" + MetadataRow(1)).string())
                .size(),
            1u);
  EXPECT_EQ(ReadEvents(Write(dir / "events.csv", kBom + EventsHeader() + "\nstop,1,2,1,\n").string()).size(),
            1u);
  // Only at the very start: elsewhere it is a bad value as before.
  const fs::path mid = Write(dir / "mid.txt", std::string("1,7,0,0,10,10\n") + kBom + "2,7,0,0,10,10\n");
  EXPECT_EQ(ErrorOf([&] { ReadTracks(mid.string()); }),
            mid.string() + ":2: error: frame: " + kBom + "2: must be a number");
}

TEST(InputFiles, ARepeatedSeqinfoKeyIsAnErrorNamingFileLineAndKey) {
  const fs::path p =
      Write(Fresh("seqinfo_dup") / "seqinfo.ini",
            "[Sequence]\nname=s\nframeRate=30\nseqLength=10\nimWidth=64\nimHeight=48\nseqLength=20\n");
  EXPECT_EQ(ErrorOf([&] { ReadSequenceInfo(p.string()); }),
            p.string() + ":7: error: seqLength: 20: key given twice in [Sequence] (first on line 4)");
  // The same key in another section is not read, so not repeated.
  const fs::path q = Write(
      p.parent_path() / "other.ini",
      "[Sequence]\nname=s\nframeRate=30\nseqLength=10\nimWidth=64\nimHeight=48\n[Other]\nseqLength=20\n");
  EXPECT_EQ(ReadSequenceInfo(q.string()).length_frames, 10);
}

std::string MetadataError(const std::string& column, const std::string& value) {
  const fs::path p = Write(Fresh("metadata_range") / "metadata.csv",
                           MetadataHeader() + "\n" + MetadataRow(1) + MetadataRow(2, column, value));
  return ErrorOf([&] { ReadMetadata(p.string()); });
}

TEST(InputFiles, MetadataValuesOutsideTheirPhysicalRangeAreErrorsNamingFileLineColumnAndRule) {
  const std::string file = (fs::path(::testing::TempDir()) /
                            "skytrack_core_input_files_metadata_range" / "metadata.csv")
                               .string();
  struct Case {
    const char* column;
    const char* bad;
    const char* rule;
    std::vector<const char*> good;  // the ends of the range, accepted
  };
  const char* lat = "must be in [-90, 90] (degrees of latitude, WGS-84)";
  const char* lon = "must be in [-180, 180] (degrees of longitude, WGS-84)";
  const char* alt = "must be in [-1000, 100000] (metres above the WGS-84 ellipsoid)";
  const char* full = "must be in [-360, 360] (degrees)";
  const char* half = "must be in [-180, 180] (degrees)";
  const char* fov = "must be in (0, 180) (degrees of field of view)";
  const std::vector<Case> cases = {
      {"sensor_latitude_deg", "1e308", lat, {"-90", "90"}},
      {"sensor_latitude_deg", "-90.5", lat, {}},
      {"frame_center_latitude_deg", "91", lat, {"nan"}},
      {"sensor_longitude_deg", "180.01", lon, {"-180", "180"}},
      {"frame_center_longitude_deg", "-181", lon, {"nan"}},
      {"sensor_true_altitude_m", "1e6", alt, {"-1000", "100000"}},
      {"sensor_true_altitude_m", "-1001", alt, {}},
      {"frame_center_elevation_m", "100001", alt, {"nan"}},
      {"sensor_hfov_deg", "0", fov, {"0.001", "179.9"}},
      {"sensor_hfov_deg", "180", fov, {}},
      {"sensor_vfov_deg", "-5", fov, {}},
      {"platform_heading_deg", "361", full, {"-360", "360"}},
      {"platform_pitch_deg", "90.5", "must be in [-90, 90] (degrees)", {"-90", "90"}},
      {"platform_roll_deg", "-180.5", half, {"-180", "180"}},
      {"sensor_relative_azimuth_deg", "720", full, {"-360", "360"}},
      {"sensor_relative_elevation_deg", "-270", half, {"-180", "180"}},
      {"sensor_relative_roll_deg", "1000", full, {"-360", "360"}},
      {"slant_range_m", "-1", "must be in [0, 10000000] (metres)", {"0", "1e7", "nan"}},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(MetadataError(c.column, c.bad),
              file + ":3: error: " + c.column + ": " + c.bad + ": " + c.rule);
    for (const char* v : c.good) EXPECT_EQ(MetadataError(c.column, v), "") << c.column << "=" << v;
  }
  // "nan" stays an error outside the four frame-centre columns, and non-finite values everywhere.
  EXPECT_EQ(MetadataError("sensor_latitude_deg", "nan"),
            file + ":3: error: sensor_latitude_deg: nan: must be finite");
  EXPECT_EQ(MetadataError("sensor_hfov_deg", "inf"),
            file + ":3: error: sensor_hfov_deg: inf: must be finite");
}

// NUL bytes: a bad value naming file and line, shown as \x00 (a raw NUL would end the message
// where it is printed as a C string, hiding the rule), as are other control bytes.
TEST(InputFiles, NulBytesAreBadValuesNamingTheLine) {
  const fs::path dir = Fresh("nul");
  const fs::path t = Write(dir / "t.txt", std::string("1,7,0,0,10,10\n2,7,0\0,0,10,10\n", 29));
  const std::string e = ErrorOf([&] { ReadTracks(t.string()); });
  EXPECT_EQ(e, t.string() + ":2: error: x: 0\\x00: must be a number");
  const fs::path ini = Write(dir / "seqinfo.ini",
                             std::string("[Sequence]\nframeRate=30\0\nseqLength=1\n", 37));
  EXPECT_EQ(ErrorOf([&] { ReadSequenceInfo(ini.string()); }),
            ini.string() + ":2: error: frameRate: 30\\x00: must be a number");
  const fs::path esc = Write(dir / "escape.txt", "1,7,0,0,10,1\x1b[31m0\n");
  EXPECT_EQ(ErrorOf([&] { ReadTracks(esc.string()); }),
            esc.string() + ":1: error: h: 1\\x1b[31m0: must be a number");
}

// A row of millions of commas is refused by its column count before it is split (it used to be
// split into as many strings first: 2.3 GB of memory for a 100 MB line).
TEST(InputFiles, AHugeRowIsRefusedByItsColumnCount) {
  const fs::path dir = Fresh("huge");
  const std::string commas(2000000, ',');
  const fs::path det = Write(dir / "det.txt", "1" + commas + "\n");
  EXPECT_EQ(ErrorOf([&] { ReadDetections(det.string()); }),
            det.string() + ":1: error: columns: 2000001: expected 7 to 10 comma-separated columns");
  const fs::path md = Write(dir / "metadata.csv", MetadataHeader() + "\n1" + commas + "\n");
  EXPECT_EQ(ErrorOf([&] { ReadMetadata(md.string()); }),
            md.string() + ":2: error: columns: 2000001: expected 17 comma-separated columns");
  const fs::path ev = Write(dir / "events.csv", EventsHeader() + "\nstop" + commas + "\n");
  EXPECT_EQ(ErrorOf([&] { ReadEvents(ev.string()); }),
            ev.string() + ":2: error: columns: 2000001: expected 5 comma-separated columns");
}

}  // namespace
}  // namespace skytrack
