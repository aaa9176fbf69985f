// STANAG 4609 out and in (media/stanag4609.h): a simulated sequence exported as H.264 + synchronous
// ST 0601 KLV in a transport stream that ffprobe reads, imported back to the same metadata within
// each mapping's step and to frames within the codec's loss; bad input is an InputError.
#include "media/stanag4609.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/mot_io.h"
#include "geometry/misb0601.h"
#include "scenario/load.h"
#include "sim/pipeline/simulator.h"

namespace skytrack::media {
namespace {
namespace fs = std::filesystem;

fs::path Dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("skytrack_media_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// 20 frames of the road scenario (5 frames/s) at 320 x 180.
const fs::path& Sequence() {
  static const fs::path seq = [] {
    const fs::path d = Dir("seq") / "seq";
    sim::pipeline::SimulateOptions o;
    o.width_px = 320;
    o.height_px = 180;
    o.frames = 20;
    sim::pipeline::SimulateToDirectory(
        scenario::LoadScenario(std::string(SKYTRACK_SCENARIOS_DIR) + "/two_runners_road.yaml"), o,
        d.string());
    return d;
  }();
  return seq;
}

std::string Shell(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Stanag4609, ExportWritesH264AndASynchronousKlvStreamThatFfprobeLists) {
  const fs::path ts = Dir("export") / "seq.ts";
  const ExportSummary s = ExportSequence(Sequence().string(), ts.string());
  EXPECT_EQ(s.frames, 20);
  EXPECT_EQ(s.klv_packets, 20);
  const std::string probe = Shell("ffprobe -v error -show_entries stream=codec_type,codec_name,r_frame_rate "
                                "-of csv=p=0 '" + ts.string() + "'");
  EXPECT_NE(probe.find("h264,video,5/1"), std::string::npos) << probe;  // the scenario's 5 frames/s
  EXPECT_NE(probe.find("klv,data"), std::string::npos) << probe;
  // One KLV packet per frame, at the frame's presentation time.
  const std::string pts = Shell("ffprobe -v error -select_streams d -show_entries packet=pts_time "
                              "-of csv=p=0 '" + ts.string() + "'");
  std::istringstream lines(pts);
  std::string line;
  int k = 0;
  double first = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line == ",") continue;
    if (k == 0) first = std::stod(line);
    EXPECT_NEAR(std::stod(line) - first, 0.2 * k, 1e-6) << line;
    ++k;
  }
  EXPECT_EQ(k, 20);
  // The same sequence gives the same file.
  const fs::path again = Dir("export_again") / "seq.ts";
  ExportSequence(Sequence().string(), again.string());
  EXPECT_EQ(Slurp(ts), Slurp(again));
}

TEST(Stanag4609, AnExportedFileImportsBackToTheMetadataWithinQuantisationAndTheFramesWithinTheCodecsLoss) {
  const fs::path ts = Dir("roundtrip") / "seq.ts";
  ExportSequence(Sequence().string(), ts.string());
  const fs::path back = Dir("roundtrip_seq") / "seq";
  const ImportSummary s = ImportFile(ts.string(), back.string());
  EXPECT_EQ(s.frames, 20);
  EXPECT_EQ(s.klv_packets, 20);
  EXPECT_EQ(s.klv_corrupt, 0);
  EXPECT_EQ(s.frames_without_metadata, 0);
  EXPECT_FALSE(fs::exists(back / "gt"));
  const SequenceInfo info = ReadSequenceInfo((back / "seqinfo.ini").string());
  EXPECT_EQ(info.length_frames, 20);
  EXPECT_EQ(info.image_width_px, 320);
  EXPECT_DOUBLE_EQ(info.frame_rate_hz, 5);
  const auto a = ReadMetadata((Sequence() / "metadata.csv").string());
  const auto b = ReadMetadata((back / "metadata.csv").string());
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(b[i].precision_time_stamp_us, a[i].precision_time_stamp_us);
    EXPECT_NEAR(b[i].sensor_latitude_deg, a[i].sensor_latitude_deg, 1e-7);
    EXPECT_NEAR(b[i].sensor_longitude_deg, a[i].sensor_longitude_deg, 1e-7);
    EXPECT_NEAR(b[i].sensor_true_altitude_m, a[i].sensor_true_altitude_m, 0.16);
    EXPECT_NEAR(b[i].platform_heading_deg, a[i].platform_heading_deg, 0.003);
    EXPECT_NEAR(b[i].platform_roll_deg, a[i].platform_roll_deg, 1e-7);
    EXPECT_NEAR(b[i].sensor_hfov_deg, a[i].sensor_hfov_deg, 0.0014);
    EXPECT_NEAR(b[i].sensor_relative_azimuth_deg, a[i].sensor_relative_azimuth_deg, 1e-6);
    EXPECT_NEAR(b[i].frame_center_latitude_deg, a[i].frame_center_latitude_deg, 1e-7);
    EXPECT_NEAR(b[i].slant_range_m, a[i].slant_range_m, 0.01);
  }
  // Frames: H.264 at crf 18, then JPEG: within a PSNR of 30 dB of the original frames.
  for (int k : {1, 10, 20}) {
    char name[32];
    std::snprintf(name, sizeof name, "img1/%06d.jpg", k);
    const cv::Mat x = cv::imread((Sequence() / name).string()), y = cv::imread((back / name).string());
    ASSERT_FALSE(y.empty()) << name;
    EXPECT_GT(cv::PSNR(x, y), 30.0) << name;
  }
}

TEST(Stanag4609, ARawKlvFileIsMatchedByTimeAndACorruptPacketIsACountedSkip) {
  const fs::path ts = Dir("rawklv") / "seq.ts";
  ExportSequence(Sequence().string(), ts.string());
  std::string klv = Slurp(Sequence() / "metadata.klv");
  const size_t one = geometry::misb0601::EncodePacket(ReadMetadata((Sequence() / "metadata.csv").string())[0]).size();
  klv[5 * one + 40] ^= 0x5a;  // frame 6's packet: its checksum no longer matches
  const fs::path raw = Dir("rawklv_file") / "seq.klv";
  std::ofstream(raw, std::ios::binary) << klv;
  const fs::path back = Dir("rawklv_seq") / "seq";
  const ImportSummary s = ImportFile(ts.string(), back.string(), raw.string());
  EXPECT_EQ(s.klv_corrupt, 1);
  EXPECT_EQ(s.frames_without_metadata, 1);
  const auto b = ReadMetadata((back / "metadata.csv").string());
  ASSERT_EQ(b.size(), 20u);
  EXPECT_TRUE(IsFrameWithoutMetadata(b[5]));
  EXPECT_FALSE(IsFrameWithoutMetadata(b[4]));
}

TEST(Stanag4609, AnMp4WithARawKlvFileImportsLikeTheTransportStream) {
  const fs::path d = Dir("mp4");
  ExportSequence(Sequence().string(), (d / "seq.ts").string());
  // The video alone in an MP4 (ffmpeg remuxes it), the metadata as the sequence's metadata.klv.
  Shell("ffmpeg -v error -y -i '" + (d / "seq.ts").string() + "' -map 0:0 -c copy '" +
        (d / "seq.mp4").string() + "'");
  ASSERT_TRUE(fs::exists(d / "seq.mp4"));
  const ImportSummary s =
      ImportFile((d / "seq.mp4").string(), (d / "back").string(), (Sequence() / "metadata.klv").string());
  EXPECT_EQ(s.frames, 20);
  EXPECT_EQ(s.frames_without_metadata, 0);
  const auto a = ReadMetadata((Sequence() / "metadata.csv").string());
  const auto b = ReadMetadata((d / "back" / "metadata.csv").string());
  ASSERT_EQ(b.size(), a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(b[i].precision_time_stamp_us, a[i].precision_time_stamp_us);
    EXPECT_NEAR(b[i].sensor_latitude_deg, a[i].sensor_latitude_deg, 1e-7);
  }
}

TEST(Stanag4609, BadInputIsAnInputErrorNamingTheFile) {
  const fs::path d = Dir("bad");
  std::ofstream(d / "not_a_video.ts") << "hello";
  EXPECT_THROW(ImportFile((d / "not_a_video.ts").string(), (d / "out").string()), InputError);
  EXPECT_THROW(ImportFile((d / "missing.ts").string(), (d / "out").string()), InputError);
  // A sequence without images cannot be exported.
  sim::pipeline::SimulateOptions o;
  o.width_px = 64;
  o.height_px = 48;
  o.frames = 2;
  o.write_images = false;
  sim::pipeline::SimulateToDirectory(
      scenario::LoadScenario(std::string(SKYTRACK_SCENARIOS_DIR) + "/two_runners_road.yaml"), o,
      (d / "noimg").string());
  try {
    ExportSequence((d / "noimg").string(), (d / "x.ts").string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no frame images"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(d / "x.ts"));
}

}  // namespace
}  // namespace skytrack::media
