// Reading sequence directories: frames, chips, metadata, and every error a user can make.
#include "tracker/sequence.h"

#include <opencv2/imgcodecs.hpp>

#include <gtest/gtest.h>

#include <sys/stat.h>

#include "core/error.h"
#include "test_sequence_util.h"
#include "tests/common/error_of.h"

namespace skytrack::tracker {
namespace {

using testing::Det;
using testing::FreshDir;
using testing::WriteSequence;
using testing::WriteText;
namespace fs = std::filesystem;

using skytrack::testing::ErrorOf;

TEST(Sequence, EveryFrameGivesAnInputEvenWithoutDetections) {
  const fs::path dir = WriteSequence(FreshDir(), 5, {Det(1, 10, 10), Det(1, 50, 60), Det(4, 5, 5)});
  const SequenceReader r(dir.string());
  EXPECT_EQ(r.num_frames(), 5);
  EXPECT_FALSE(r.has_images());
  EXPECT_FALSE(r.has_metadata());
  const FrameInput f1 = r.ReadFrame(1);
  ASSERT_EQ(f1.observations.size(), 2u);
  EXPECT_TRUE(f1.observations[0].chip.empty());
  EXPECT_EQ(f1.context.frame, 1);
  EXPECT_EQ(f1.context.t_s, 0);
  EXPECT_EQ(f1.context.image_width_px, 640);
  EXPECT_EQ(f1.context.metadata, nullptr);
  const FrameInput f2 = r.ReadFrame(2);
  EXPECT_TRUE(f2.observations.empty());
  EXPECT_NEAR(f2.context.t_s, 1.0 / 30, 1e-12);
  EXPECT_EQ(r.ReadFrame(4).observations.size(), 1u);
}

TEST(Sequence, ChipsAreCutResizedAndNormalisedPerChannel) {
  const fs::path dir = WriteSequence(FreshDir(), 2, {Det(1, 100, 50, 30, 60), Det(1, 620, 460, 40, 40)});
  // A gradient image with a distinct colour per channel.
  cv::Mat img(480, 640, CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(x % 256, y % 256, (x + y) % 256);
  fs::create_directories(dir / "img1");
  ASSERT_TRUE(cv::imwrite((dir / "img1" / "000001.png").string(), img));
  ASSERT_TRUE(cv::imwrite((dir / "img1" / "000002.png").string(), img));
  const SequenceReader r(dir.string());
  ASSERT_TRUE(r.has_images());
  const FrameInput f = r.ReadFrame(1);
  ASSERT_EQ(f.observations.size(), 2u);
  for (const Observation& o : f.observations) {
    const cv::Mat& c = o.chip;
    ASSERT_FALSE(c.empty());
    EXPECT_EQ(c.rows, kChipSizePx);
    EXPECT_EQ(c.cols, kChipSizePx);
    EXPECT_EQ(c.type(), CV_32FC3);
    cv::Scalar mean, sd;
    cv::meanStdDev(c, mean, sd);
    for (int ch = 0; ch < 3; ++ch) {
      EXPECT_NEAR(mean[ch], 0, 1e-4);
      EXPECT_NEAR(sd[ch], 1, 1e-3);
    }
  }
  // The chip of a box partly outside the image is cut from the clamped box.
  const cv::Mat clamped = CutChip(img, {620, 460, 40, 40});
  const cv::Mat inside = CutChip(img, {620, 460, 20, 20});
  EXPECT_LT(cv::norm(clamped, inside, cv::NORM_L2SQR), 1e-6);
  EXPECT_TRUE(CutChip(img, {700, 10, 20, 20}).empty());
  EXPECT_TRUE(CutChip(img, {1e300, 1e300, 1e300, 1e300}).empty());
  EXPECT_FALSE(CutChip(img, {-1e300, -1e300, 2e300, 2e300}).empty());  // the whole image
}

// The local background of a detection: the same size beside it, right, else left, else below,
// else above, inside the image and clear of every detection of the frame.
// Colour constancy by the frame: the same chip under another light and tint of its whole frame
// is balanced to the same pixels (up to 8-bit rounding); without a frame the chip is its own
// reference.
TEST(Sequence, ABalancedChipIgnoresTheFramesLightAndTint) {
  cv::Mat frame(120, 160, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(frame, cv::RNG::UNIFORM, 40, 160);
  frame(cv::Rect(70, 40, 12, 30)).setTo(cv::Scalar(30, 60, 150));  // a red shirt
  cv::Mat other;
  cv::multiply(frame, cv::Scalar(0.55, 0.7, 0.9), other);  // dimmer and warmer
  const BoundingBox box{68, 38, 16, 34};
  const cv::Scalar m = FrameMeanBgr(frame), mo = FrameMeanBgr(other);
  EXPECT_NEAR(mo[0], 0.55 * m[0], 1.0);
  EXPECT_NEAR(mo[2], 0.9 * m[2], 1.0);
  const cv::Mat a = BalanceChipToFrame(CutChipPixels(frame, box), m);
  const cv::Mat b = BalanceChipToFrame(CutChipPixels(other, box), mo);
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  EXPECT_LT(cv::mean(diff)[0] + cv::mean(diff)[1] + cv::mean(diff)[2], 3 * 2.0);
  // Raw, the two chips differ by far more.
  cv::absdiff(CutChipPixels(frame, box), CutChipPixels(other, box), diff);
  EXPECT_GT(cv::mean(diff)[0], 20);
  // The balanced frame's mean is the grey level in every channel.
  const cv::Scalar balanced = cv::mean(BalanceChipToFrame(CutChipPixels(frame, {0, 0, 160, 120}), m));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(balanced[c], kGreyWorldLevel, 3) << c;
  // No frame colour: the chip's own mean colour becomes the grey level.
  const cv::Scalar own = cv::mean(BalanceChipToFrame(CutChipPixels(frame, box), cv::Scalar(0, 0, 0)));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(own[c], kGreyWorldLevel, 3) << c;
  EXPECT_THROW(BalanceChipToFrame(cv::Mat(10, 10, CV_32FC3), m), std::invalid_argument);
  // A grey frame's mean is its value in every channel.
  const cv::Scalar g = FrameMeanBgr(cv::Mat(4, 4, CV_8UC1, cv::Scalar(77)));
  EXPECT_EQ(g, cv::Scalar(77, 77, 77));
}

TEST(Sequence, TheBackgroundBoxLiesBesideTheDetectionClearOfTheOthers) {
  const BoundingBox a{100, 100, 20, 40};
  BoundingBox bg;
  ASSERT_TRUE(BackgroundBoxBeside(a, {a}, 640, 480, &bg));
  EXPECT_DOUBLE_EQ(bg.x_px, 130);
  EXPECT_DOUBLE_EQ(bg.y_px, 100);
  EXPECT_DOUBLE_EQ(bg.w_px, 20);
  EXPECT_DOUBLE_EQ(bg.h_px, 40);
  // Another detection on the right: the left.
  const BoundingBox right{135, 110, 20, 40};
  ASSERT_TRUE(BackgroundBoxBeside(a, {a, right}, 640, 480, &bg));
  EXPECT_DOUBLE_EQ(bg.x_px, 70);
  // At the right edge: the left; both sides taken: below; below off the image too: above.
  ASSERT_TRUE(BackgroundBoxBeside({610, 100, 20, 40}, {}, 640, 480, &bg));
  EXPECT_DOUBLE_EQ(bg.x_px, 580);
  const BoundingBox left{75, 90, 20, 40};
  ASSERT_TRUE(BackgroundBoxBeside(a, {a, right, left}, 640, 480, &bg));
  EXPECT_DOUBLE_EQ(bg.x_px, 100);
  EXPECT_DOUBLE_EQ(bg.y_px, 160);
  ASSERT_TRUE(BackgroundBoxBeside(a, {a, right, left}, 640, 190, &bg));
  EXPECT_DOUBLE_EQ(bg.y_px, 40);
  // Nowhere free, a box too large for its image, a degenerate box: none.
  const BoundingBox above{110, 45, 20, 40};
  EXPECT_FALSE(BackgroundBoxBeside(a, {a, right, left, above}, 640, 150, &bg));
  EXPECT_FALSE(BackgroundBoxBeside({10, 10, 300, 200}, {}, 640, 480, &bg));
  EXPECT_FALSE(BackgroundBoxBeside({10, 10, 0, 20}, {}, 640, 480, &bg));
  // The reader cuts it like the chip.
  const fs::path dir = WriteSequence(FreshDir(), 1, {Det(1, 100, 100, 20, 40), Det(1, 330, 10, 300, 460)});
  cv::Mat img(480, 640, CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b(x % 256, y % 256, 7);
  fs::create_directories(dir / "img1");
  ASSERT_TRUE(cv::imwrite((dir / "img1" / "000001.png").string(), img));
  const FrameInput f = SequenceReader(dir.string()).ReadFrame(1);
  ASSERT_EQ(f.observations.size(), 2u);
  const cv::Mat expected = CutChipPixels(img, {130, 100, 20, 40});
  ASSERT_FALSE(f.observations[0].background_pixels.empty());
  EXPECT_EQ(cv::norm(f.observations[0].background_pixels, expected, cv::NORM_INF), 0);
  EXPECT_TRUE(f.observations[1].background_pixels.empty());  // no room beside a full-height box
}

TEST(Sequence, MetadataRowsAttachToTheirFrames) {
  const fs::path dir = WriteSequence(FreshDir(), 3, {Det(2, 10, 10)});
  std::vector<FrameMetadata> rows(3);
  for (int i = 0; i < 3; ++i) {
    rows[i].frame = i + 1;
    rows[i].sensor_hfov_deg = 10 + i;
    rows[i].sensor_vfov_deg = 6;
  }
  WriteMetadata((dir / "metadata.csv").string(), rows);
  const SequenceReader r(dir.string());
  ASSERT_TRUE(r.has_metadata());
  const FrameInput f = r.ReadFrame(2);
  ASSERT_NE(f.context.metadata, nullptr);
  EXPECT_EQ(f.context.metadata->frame, 2);
  EXPECT_EQ(f.context.metadata->sensor_hfov_deg, 11);
}

TEST(Sequence, MissingAndMalformedFilesAreErrorsNamingTheFile) {
  const fs::path root = FreshDir();
  EXPECT_NE(ErrorOf([&] { SequenceReader((root / "nope").string()); }).find("nope"),
            std::string::npos);
  // No seqinfo.ini.
  EXPECT_NE(ErrorOf([&] { SequenceReader r(root.string()); }).find("seqinfo.ini"),
            std::string::npos);
  // No det.txt.
  const fs::path a = FreshDir("_a");
  WriteSequence(a, 3, {});
  fs::remove(a / "det" / "det.txt");
  EXPECT_NE(ErrorOf([&] { SequenceReader r(a.string()); }).find("det.txt"), std::string::npos);
  // Malformed det line: file and line.
  const fs::path b = FreshDir("_b");
  WriteSequence(b, 3, {});
  WriteText(b / "det" / "det.txt", "1,-1,10,10,20,40,0.9,1,-1,-1\n2,-1,ten,10,20,40,0.9,1,-1,-1\n");
  const std::string eb = ErrorOf([&] { SequenceReader r(b.string()); });
  EXPECT_NE(eb.find("det.txt:2"), std::string::npos) << eb;
  EXPECT_NE(eb.find("ten"), std::string::npos) << eb;
  // Detection beyond seqLength.
  const fs::path c = FreshDir("_c");
  WriteSequence(c, 3, {Det(4, 1, 1)});
  const std::string ec = ErrorOf([&] { SequenceReader r(c.string()); });
  EXPECT_NE(ec.find("seqLength"), std::string::npos) << ec;
  // No image size.
  const fs::path d = FreshDir("_d");
  WriteSequence(d, 3, {}, 0, 480);
  EXPECT_NE(ErrorOf([&] { SequenceReader r(d.string()); }).find("imWidth"), std::string::npos);
  // Metadata without a row for every frame.
  const fs::path e = FreshDir("_e");
  WriteSequence(e, 3, {});
  std::vector<FrameMetadata> rows(2);
  rows[0].frame = 1;
  rows[1].frame = 3;
  for (FrameMetadata& m : rows) m.sensor_hfov_deg = m.sensor_vfov_deg = 10;  // fields of view > 0
  WriteMetadata((e / "metadata.csv").string(), rows);
  const std::string ee = ErrorOf([&] { SequenceReader r(e.string()); });
  EXPECT_NE(ee.find("metadata.csv"), std::string::npos) << ee;
  EXPECT_NE(ee.find("frame: 2"), std::string::npos) << ee;
  // Image folder present but a frame's image missing (only read when the frame has detections).
  const fs::path g = FreshDir("_g");
  WriteSequence(g, 3, {Det(2, 1, 1)});
  fs::create_directories(g / "img1");
  const SequenceReader rg(g.string());
  EXPECT_NO_THROW(rg.ReadFrame(1));
  EXPECT_NE(ErrorOf([&] { rg.ReadFrame(2); }).find("000002.png"), std::string::npos);
  // An image of the wrong size.
  cv::Mat small(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
  ASSERT_TRUE(cv::imwrite((g / "img1" / "000002.png").string(), small));
  EXPECT_NE(ErrorOf([&] { rg.ReadFrame(2); }).find("10x10"), std::string::npos);
}


// A .jpg cut part-way decodes (libjpeg fills the rest grey and warns) but is not the frame:
// it is tracked without chips, counted and named on stderr; an undecodable file likewise.
TEST(Sequence, ACutOrCorruptJpegFrameIsTrackedWithoutChipsAndCounted) {
  const fs::path dir = WriteSequence(FreshDir(), 3, {Det(1, 100, 50), Det(2, 100, 50), Det(3, 100, 50)});
  SequenceInfo info = ReadSequenceInfo((dir / "seqinfo.ini").string());
  info.image_ext = ".jpg";
  WriteSequenceInfo((dir / "seqinfo.ini").string(), info);
  cv::Mat img(480, 640, CV_8UC3);
  cv::randu(img, 0, 255);
  fs::create_directories(dir / "img1");
  for (const char* f : {"000001.jpg", "000002.jpg", "000003.jpg"})
    ASSERT_TRUE(cv::imwrite((dir / "img1" / f).string(), img));
  // Frame 2 cut to half its bytes, frame 3 garbage with a valid end marker.
  const fs::path cut = dir / "img1" / "000002.jpg";
  fs::resize_file(cut, fs::file_size(cut) / 2);
  WriteText(dir / "img1" / "000003.jpg", std::string("not a jpeg\xff\xd9", 12));
  const SequenceReader r(dir.string());
  ::testing::internal::CaptureStderr();
  const FrameInput f1 = r.ReadFrame(1);
  const FrameInput f2 = r.ReadFrame(2);
  const FrameInput f3 = r.ReadFrame(3);
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(f1.observations.size(), 1u);
  EXPECT_FALSE(f1.observations[0].chip.empty());
  ASSERT_EQ(f2.observations.size(), 1u);
  EXPECT_TRUE(f2.observations[0].chip.empty());
  ASSERT_EQ(f3.observations.size(), 1u);
  EXPECT_TRUE(f3.observations[0].chip.empty());
  EXPECT_EQ(r.frames_unreadable_image(), 2);
  EXPECT_NE(err.find("warning: " + cut.string() +
                     ": JPEG has no end marker (file cut part-way?); frame 2 is tracked without "
                     "image chips"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("000003.jpg: cannot decode image; frame 3"), std::string::npos) << err;
  EXPECT_EQ(err.find("Premature end of JPEG"), std::string::npos) << "cut file was not decoded";
}

TEST(Sequence, AFileWhereTheImageFolderOrDetFileBelongsIsAnError) {
  const fs::path a = WriteSequence(FreshDir(), 3, {Det(1, 10, 10)});
  WriteText(a / "img1", "a file\n");
  EXPECT_EQ(ErrorOf([&] { SequenceReader r(a.string()); }),
            (a / "img1").string() +
                ": error: imDir of seqinfo.ini names a file, expected the folder of frame images "
                "(remove it to run without images)");
  const fs::path b = WriteSequence(FreshDir("_det"), 3, {Det(1, 10, 10)});
  fs::remove(b / "det" / "det.txt");
  fs::create_directories(b / "det" / "det.txt");
  EXPECT_EQ(ErrorOf([&] { SequenceReader r(b.string()); }),
            (b / "det" / "det.txt").string() + ": error: cannot read: is a directory (expected a file)");
}

// A folder or a named FIFO in a frame image's place is a broken sequence, named: never a
// warning about an undecodable JPEG, never a reader blocked on a FIFO without a writer.
TEST(Sequence, AFolderOrAFifoWhereAFrameImageBelongsIsAnErrorNamingIt) {
  const fs::path dir = WriteSequence(FreshDir(), 3, {Det(1, 100, 50), Det(2, 100, 50), Det(3, 100, 50)});
  SequenceInfo info = ReadSequenceInfo((dir / "seqinfo.ini").string());
  info.image_ext = ".jpg";
  WriteSequenceInfo((dir / "seqinfo.ini").string(), info);
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(90, 120, 150));
  fs::create_directories(dir / "img1");
  ASSERT_TRUE(cv::imwrite((dir / "img1" / "000001.jpg").string(), img));
  fs::create_directories(dir / "img1" / "000002.jpg");
  ASSERT_EQ(::mkfifo((dir / "img1" / "000003.jpg").c_str(), 0600), 0);
  const SequenceReader r(dir.string());
  EXPECT_FALSE(r.ReadFrame(1).observations[0].chip.empty());
  EXPECT_EQ(skytrack::testing::ErrorOf([&] { r.ReadFrame(2); }),
            (dir / "img1" / "000002.jpg").string() +
                ": error: cannot read: is a directory (expected a file)");
  EXPECT_EQ(skytrack::testing::ErrorOf([&] { r.ReadFrame(3); }),
            (dir / "img1" / "000003.jpg").string() +
                ": error: cannot read: is a FIFO (named pipe), not a regular file (a pipe is read "
                "only when given as <(...) or /dev/stdin)");
  EXPECT_EQ(r.frames_unreadable_image(), 0);
}

// seqLength at its limit with one detection costs no memory or time per empty frame up front.
TEST(Sequence, ALongSequenceIsNotAllocatedBySeqLength) {
  const fs::path dir = WriteSequence(FreshDir(), kMaxSequenceFrames, {Det(2, 10, 10)});
  const SequenceReader r(dir.string());
  EXPECT_EQ(r.num_frames(), kMaxSequenceFrames);
  EXPECT_EQ(r.ReadFrame(2).observations.size(), 1u);
  EXPECT_TRUE(r.ReadFrame(kMaxSequenceFrames).observations.empty());
}

}  // namespace
}  // namespace skytrack::tracker
