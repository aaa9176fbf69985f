#include "core/mot_io.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <cmath>
#include <limits>
#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/common/error_of.h"

namespace skytrack {
namespace {

std::string ErrorOf(const std::string& text, int kind) {
  std::istringstream in(text);
  return skytrack::testing::ErrorOf([&] {
    if (kind == 0) ParseGroundTruth(in, "gt.txt");
    if (kind == 1) ParseDetections(in, "det.txt");
    if (kind == 2) ParseTracks(in, "tracks.txt");
  });
}

TEST(MotIo, GroundTruthRoundTripsExactly) {
  std::vector<GroundTruthBox> rows = {{1, 3, {10.5, 20.25, 30, 40.125}, true, 1, 0.8765432109876},
                                      {2, 4, {0, 0, 1e-3, 7}, false, 3, 1}};
  std::ostringstream out;
  WriteGroundTruth(out, rows);
  std::istringstream in(out.str());
  auto back = ParseGroundTruth(in, "mem");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].frame, 1);
  EXPECT_EQ(back[0].id, 3);
  EXPECT_EQ(back[0].box.y_px, 20.25);
  EXPECT_EQ(back[0].visibility, 0.8765432109876);
  EXPECT_FALSE(back[1].consider);
  EXPECT_EQ(back[1].class_id, 3);
  std::ostringstream again;
  WriteGroundTruth(again, back);
  EXPECT_EQ(out.str(), again.str());
}

TEST(MotIo, DetectionsAndTracksRoundTrip) {
  std::vector<Detection> dets = {{5, {1, 2, 3, 4}, 0.625, 1}};
  std::ostringstream o1;
  WriteDetections(o1, dets);
  EXPECT_EQ(o1.str(), "5,-1,1,2,3,4,0.625,1,-1,-1\n");
  std::istringstream i1(o1.str());
  EXPECT_EQ(ParseDetections(i1, "m")[0].score, 0.625);
  std::vector<TrackBox> tracks = {{7, 12, {1.5, 2, 3, 4}, 1}};
  std::ostringstream o2;
  WriteTracks(o2, tracks);
  EXPECT_EQ(o2.str(), "7,12,1.5,2,3,4,1,-1,-1,-1\n");
}

TEST(MotIo, TrackClassIsColumnEightWhenAWholeNumberOfAtLeastOne) {
  std::vector<TrackBox> tracks = {{7, 12, {1.5, 2, 3, 4}, 0.5, 3}};
  std::ostringstream out;
  WriteTracks(out, tracks);
  EXPECT_EQ(out.str(), "7,12,1.5,2,3,4,0.5,3,-1,-1\n");
  std::istringstream in(out.str() +
                        "1,1,0,0,1,1,1,-1,-1,-1\n"   // MOTChallenge's -1: no class
                        "1,2,0,0,1,1,1,2.5,0,0\n"    // a MOT15 world coordinate: no class
                        "1,3,0,0,1,1\n"              // six columns: no class
                        "1,4,0,0,1,1,1,1\n");
  const auto rows = ParseTracks(in, "t.txt");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].class_id, 3);
  EXPECT_EQ(rows[1].class_id, -1);
  EXPECT_EQ(rows[2].class_id, -1);
  EXPECT_EQ(rows[3].class_id, -1);
  EXPECT_EQ(rows[4].class_id, 1);
  std::istringstream bad("1,1,0,0,1,1,1,car\n");
  try {
    ParseTracks(bad, "t.txt");
    FAIL() << "a non-numeric class must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.txt:1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("class"), std::string::npos) << e.what();
  }
}

TEST(MotIo, ReadsMot15TenColumnGroundTruth) {
  std::istringstream in("1,1,399,182,121,229,1,-1,-1,-1\n\n2,1,400,182,121,229,1,-1,-1,-1\n");
  EXPECT_EQ(ParseGroundTruth(in, "gt").size(), 2u);
}

TEST(MotIo, WrongColumnCountNamesFileAndLine) {
  EXPECT_EQ(ErrorOf("1,1,2,3,4,5,1,1,1\n1,2,3\n", 0),
            "gt.txt:2: error: columns: 3: expected 9 to 10 comma-separated columns");
}

TEST(MotIo, NonNumericFieldIsAnError) {
  EXPECT_EQ(ErrorOf("1,-1,abc,3,4,5,0.9\n", 1), "det.txt:1: error: x: abc: must be a number");
}

TEST(MotIo, NegativeWidthOrHeightIsAnError) {
  EXPECT_EQ(ErrorOf("1,1,2,3,-4,5\n", 2), "tracks.txt:1: error: w: -4: width must be >= 0");
  EXPECT_EQ(ErrorOf("1,1,2,3,4,-5\n", 2), "tracks.txt:1: error: h: -5: height must be >= 0");
}

TEST(MotIo, FrameBelowOneIsAnError) {
  EXPECT_EQ(ErrorOf("0,1,2,3,4,5\n", 2), "tracks.txt:1: error: frame: 0: must be >= 1");
}

TEST(MotIo, NanIsAnError) {
  EXPECT_EQ(ErrorOf("1,1,nan,3,4,5\n", 2), "tracks.txt:1: error: x: nan: must be finite");
}


// ---- Bad input: out-of-range numbers, folders, files cut part-way ----

namespace fs = std::filesystem;

fs::path TempFile(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(::testing::TempDir()) / "skytrack_core_mot_io";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

template <typename Fn>
std::string ErrorOfCall(Fn fn) {
  return skytrack::testing::ErrorOf(fn);
}

std::string SeqinfoError(const std::string& key, const std::string& value) {
  std::string text = "[Sequence]\nname=s\nframeRate=30\nseqLength=10\nimWidth=64\nimHeight=48\n";
  const size_t at = text.find(key + "=");
  const size_t end = text.find('\n', at);
  text.replace(at, end - at, key + "=" + value);
  const fs::path p = TempFile("seqinfo_" + key + ".ini", text);
  return ErrorOfCall([&] { ReadSequenceInfo(p.string()); });
}

TEST(MotIo, SeqLengthBeyondTheLimitIsAnErrorNamingFileKeyValueAndRule) {
  const std::string rule = ": must be an integer in [0, 1000000] (frames; kMaxSequenceFrames of core/mot_io.h)";
  for (const char* v : {"2000000000", "100000000", "1000001", "3e11", "-1"}) {
    const std::string e = SeqinfoError("seqLength", v);
    EXPECT_NE(e.find("seqinfo_seqLength.ini:4: error: seqLength: " + std::string(v) + rule),
              std::string::npos) << e;
  }
  EXPECT_NE(SeqinfoError("seqLength", "12.5").find("seqLength: 12.5: must be an integer"),
            std::string::npos);
  EXPECT_EQ(SeqinfoError("seqLength", "1000000"), "");
}

TEST(MotIo, ImageSizeBeyondTheLimitIsAnError) {
  EXPECT_NE(SeqinfoError("imWidth", "1e30").find(
                "imWidth: 1e30: must be an integer in [0, 65535] (pixels)"),
            std::string::npos);
  EXPECT_NE(SeqinfoError("imHeight", "70000").find("imHeight: 70000: must be an integer in [0, 65535]"),
            std::string::npos);
}

TEST(MotIo, IntegersTooLargeForTheirTypeAreErrorsNotCasts) {
  EXPECT_EQ(ErrorOf("3e11,1,2,3,4,5\n", 2),
            "tracks.txt:1: error: frame: 3e11: must be an integer in [-2000000000, 2000000000]");
  EXPECT_EQ(ErrorOf("1,-1e300,2,3,4,5\n", 2),
            "tracks.txt:1: error: id: -1e300: must be an integer in [-2000000000, 2000000000]");
  std::string meta = MetadataHeader() + "\n1,1e30";
  for (int i = 0; i < 15; ++i) meta += ",0";
  const fs::path p = TempFile("metadata_big_ts.csv", meta + "\n");
  EXPECT_EQ(ErrorOfCall([&] { ReadMetadata(p.string()); }),
            p.string() + ":2: error: precision_time_stamp_us: 1e30: must be an integer in "
                         "[-9007199254740992, 9007199254740992] (microseconds)");
}

// A camera looking above the horizon has no frame centre: the simulator writes "nan" there, and
// the reader takes it back (only in those four columns).
TEST(MotIo, MetadataWithoutAFrameCentreRoundTripsAsNan) {
  FrameMetadata up;
  up.frame = 1;
  up.sensor_hfov_deg = 10;
  up.sensor_vfov_deg = 6;
  up.slant_range_m = up.frame_center_latitude_deg = up.frame_center_longitude_deg =
      up.frame_center_elevation_m = std::numeric_limits<double>::quiet_NaN();
  const fs::path p = TempFile("metadata_nan.csv", "");
  WriteMetadata(p.string(), {up});
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find(",nan,nan,nan,nan\n"), std::string::npos) << text.str();
  const auto rows = ReadMetadata(p.string());
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(std::isnan(rows[0].slant_range_m));
  EXPECT_TRUE(std::isnan(rows[0].frame_center_elevation_m));
  EXPECT_EQ(rows[0].sensor_hfov_deg, 10);
  // Elsewhere "nan" is still an error.
  std::string meta = MetadataHeader() + "\n1,0,nan";
  for (int i = 0; i < 14; ++i) meta += ",0";
  const fs::path q = TempFile("metadata_nan_heading.csv", meta + "\n");
  EXPECT_EQ(ErrorOfCall([&] { ReadMetadata(q.string()); }),
            q.string() + ":2: error: platform_heading_deg: nan: must be finite");
}

TEST(MotIo, AFolderWhereAFileBelongsIsAnError) {
  const fs::path dir = fs::path(::testing::TempDir()) / "skytrack_core_mot_io_dir" / "det.txt";
  fs::create_directories(dir);
  const std::string expected = dir.string() + ": error: cannot read: is a directory (expected a file)";
  EXPECT_EQ(ErrorOfCall([&] { ReadDetections(dir.string()); }), expected);
  EXPECT_EQ(ErrorOfCall([&] { ReadGroundTruth(dir.string()); }), expected);
  EXPECT_EQ(ErrorOfCall([&] { ReadTracks(dir.string()); }), expected);
  EXPECT_EQ(ErrorOfCall([&] { ReadSequenceInfo(dir.string()); }), expected);
  EXPECT_EQ(ErrorOfCall([&] { ReadMetadata(dir.string()); }), expected);
}

TEST(MotIo, ALastLineWithoutNewlineIsAnErrorSayingTheFileLooksCut) {
  EXPECT_EQ(ErrorOf("1,1,2,3,4,5\n2,1,2,3,4,5", 2),
            "tracks.txt:2: error: line: last line has no newline: the file looks cut part-way "
            "(every row must end with a newline)");
  EXPECT_EQ(ErrorOf("1,1,2,3,4,5\n\n", 2), "") << "blank lines at the end are fine";
}

// Every cut of a written file either ends at a row boundary (and reads as exactly those rows)
// or is an error: no cut reads as a different, valid shorter file.
TEST(MotIo, EveryCutInsideARowIsAnErrorForEveryFormat) {
  std::vector<GroundTruthBox> gt;
  std::vector<TrackBox> tracks;
  std::vector<Detection> dets;
  for (int f = 1; f <= 6; ++f) {
    gt.push_back({f, 2, {10.5 * f, 20.25, 30, 40.125}, true, 1, 0.875});
    tracks.push_back({f, 3, {1.5 * f, 2, 30, 60}, 0.75});
    dets.push_back({f, {100.0 / f, 7, 20, 40}, 0.5, 1});
  }
  std::ostringstream go, to, dout;
  WriteGroundTruth(go, gt);
  WriteTracks(to, tracks);
  WriteDetections(dout, dets);
  for (int kind = 0; kind < 3; ++kind) {
    const std::string full = kind == 0 ? go.str() : kind == 1 ? dout.str() : to.str();
    for (size_t cut = 1; cut < full.size(); ++cut) {
      const std::string part = full.substr(0, cut);
      const size_t rows = std::count(part.begin(), part.end(), '\n');
      std::istringstream in(part);
      size_t got = 0;
      bool error = false;
      try {
        got = kind == 0 ? ParseGroundTruth(in, "f").size()
                        : kind == 1 ? ParseDetections(in, "f").size() : ParseTracks(in, "f").size();
      } catch (const InputError&) {
        error = true;
      }
      if (part.back() == '\n') {
        EXPECT_FALSE(error) << "cut at a row boundary, kind " << kind << " at " << cut;
        EXPECT_EQ(got, rows);
      } else {
        EXPECT_TRUE(error) << "cut inside a row read as valid, kind " << kind << " at " << cut;
      }
    }
  }
  // metadata.csv through the file reader (the header row is checked whole).
  std::vector<FrameMetadata> md(2);
  for (int i = 0; i < 2; ++i) {
    md[i].frame = i + 1;
    md[i].precision_time_stamp_us = 1700000000000000 + i * 33333;
    md[i].sensor_hfov_deg = 10.25;
    md[i].sensor_vfov_deg = 5.75;
  }
  const fs::path full = TempFile("metadata_full.csv", "");
  WriteMetadata(full.string(), md);
  std::ifstream fin(full, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(fin)), std::istreambuf_iterator<char>());
  for (size_t cut = 1; cut < text.size(); ++cut) {
    const fs::path p = TempFile("metadata_cut.csv", text.substr(0, cut));
    const std::string e = ErrorOfCall([&] { ReadMetadata(p.string()); });
    if (text[cut - 1] == '\n') {
      EXPECT_EQ(e, "") << cut;
    } else {
      EXPECT_NE(e, "") << "cut metadata.csv read as valid at " << cut;
    }
  }
}

TEST(MotIo, WritersReportAFailedWriteNamingTheFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::vector<TrackBox> rows = {{1, 1, {1, 2, 3, 4}, 1}};
  EXPECT_EQ(ErrorOfCall([&] { WriteTracks("/dev/full", rows); }),
            "/dev/full: error: cannot write: No space left on device");
  SequenceInfo info;
  EXPECT_NE(ErrorOfCall([&] { WriteSequenceInfo("/dev/full", info); }).find("/dev/full"),
            std::string::npos);
  EXPECT_NE(ErrorOfCall([&] { WriteMetadata("/dev/full", {}); }).find("No space left"),
            std::string::npos);
}

}  // namespace
}  // namespace skytrack
