// The re-identification dataset: Market-1501 layout and names, splits, determinism.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "learn/market.h"
#include "learn/sequence_chips.h"
#include <opencv2/imgproc.hpp>
#include "tests/learn/test_data.h"

namespace skytrack::learn {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(MarketName, FormatsAndParsesTheMarket1501Form) {
  EXPECT_EQ(FormatMarketName({7, 2, 1, 123, 1}), "0007_c2s1_000123_01.jpg");
  EXPECT_EQ(FormatMarketName({-1, 3, 2, 5, 0}), "-1_c3s2_000005_00.jpg");
  MarketName n;
  ASSERT_TRUE(ParseMarketName("1501_c6s4_001234_03.jpg", &n));
  EXPECT_EQ(n.identity, 1501);
  EXPECT_EQ(n.camera, 6);
  EXPECT_EQ(n.sequence, 4);
  EXPECT_EQ(n.frame, 1234);
  EXPECT_EQ(n.box, 3);
  ASSERT_TRUE(ParseMarketName("-1_c1s1_000001_00.jpg", &n));
  EXPECT_EQ(n.identity, -1);
  EXPECT_FALSE(ParseMarketName("0007_c0s1_000123_01.jpg", &n));  // cameras count from 1
  EXPECT_FALSE(ParseMarketName("7_c1s1_000123_01.jpg", &n));
  EXPECT_FALSE(ParseMarketName("0007_c1s1_000123_01.txt", &n));
}

TEST(MarketSplit, ANameOutsideTheLayoutIsAnErrorNamingTheFile) {
  const std::string dir = testing::FreshDir("badname");
  fs::create_directories(fs::path(dir) / kQueryDir);
  std::ofstream(fs::path(dir) / kQueryDir / "person.jpg") << "x";
  try {
    ReadMarketSplit(dir, kQueryDir);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("person.jpg"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadMarketSplit(dir, kGalleryDir), InputError);  // missing folder
}

TEST(ReidDataset, WritesTheMarketLayoutWithDisjointSplitsAndTwoCamerasPerTestIdentity) {
  const std::string dir = testing::FreshDir("layout");
  const ReidDatasetSummary s = GenerateReidDataset(testing::TinyOptions(dir));
  const auto train = ReadMarketSplit(dir, kTrainDir);
  const auto gallery = ReadMarketSplit(dir, kGalleryDir);
  const auto query = ReadMarketSplit(dir, kQueryDir);
  EXPECT_EQ(int(train.size()), s.train_chips);
  EXPECT_EQ(int(gallery.size()), s.gallery_chips);
  EXPECT_EQ(int(query.size()), s.query_chips);
  ASSERT_GT(s.train_identities, 2);
  ASSERT_GT(s.test_identities, 2);
  std::set<int> train_ids, test_ids;
  std::map<int, std::set<int>> test_cameras;
  for (const auto& im : train) train_ids.insert(im.name.identity);
  for (const auto* split : {&gallery, &query})
    for (const auto& im : *split) {
      test_ids.insert(im.name.identity);
      test_cameras[im.name.identity].insert(im.name.camera);
    }
  for (int id : test_ids) {
    EXPECT_EQ(train_ids.count(id), 0u) << "identity " << id << " in both splits";
    EXPECT_GE(test_cameras[id].size(), 2u) << "identity " << id;
  }
  // Every query has a gallery entry of its identity from another camera.
  for (const auto& q : query) {
    bool good = false;
    for (const auto& g : gallery)
      good |= g.name.identity == q.name.identity && g.name.camera != q.name.camera;
    EXPECT_TRUE(good) << q.path;
  }
  // Chips are 100x100 8-bit colour.
  const cv::Mat chip = cv::imread(train.front().path, cv::IMREAD_UNCHANGED);
  EXPECT_EQ(chip.rows, 100);
  EXPECT_EQ(chip.cols, 100);
  EXPECT_EQ(chip.type(), CV_8UC3);
  // Every training chip has its target's mask (masks/NAME.png, 100x100, 8-bit): the target covers
  // some of the chip (all of it for the smallest); the test splits have none.
  int masks = 0;
  for (const auto& im : train) {
    const fs::path mp = fs::path(dir) / kMaskDir / (fs::path(im.path).stem().string() + ".png");
    const cv::Mat mask = cv::imread(mp.string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(mask.empty()) << mp;
    EXPECT_EQ(mask.type(), CV_8UC1);
    EXPECT_EQ(mask.size(), cv::Size(100, 100));
    const double covered = cv::countNonZero(mask) / 1e4;
    EXPECT_GT(covered, 0.02) << mp;
    ++masks;
  }
  EXPECT_EQ(int(std::distance(fs::directory_iterator(fs::path(dir) / kMaskDir), fs::directory_iterator())), masks);
  // The manifest records the options, the identities and look-alike pairs.
  const auto m = nlohmann::json::parse(Slurp(fs::path(dir) / "manifest.json"));
  EXPECT_EQ(m["options"]["identities"], 16);
  EXPECT_EQ(m["identities"].size(), 16u);
  EXPECT_EQ(m["cameras"].size(), size_t(s.sequences));
  ASSERT_EQ(m["lookalike_pairs"].size(), 2u);
  EXPECT_GT(s.chip_height_max_px, s.chip_height_min_px);
}

TEST(ReidDataset, TheSameSeedGivesIdenticalFilesAndAnotherSeedDifferent) {
  const std::string a = testing::FreshDir("det_a"), b = testing::FreshDir("det_b"),
                    c = testing::FreshDir("det_c");
  auto o = testing::TinyOptions(a);
  o.identities = 8;
  GenerateReidDataset(o);
  o.out_dir = b;
  GenerateReidDataset(o);
  o.out_dir = c;
  o.seed = 2;
  GenerateReidDataset(o);
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(a))
    if (e.is_regular_file()) files.push_back(fs::relative(e.path(), a).string());
  ASSERT_GT(files.size(), 10u);
  for (const std::string& f : files) {
    ASSERT_TRUE(fs::exists(fs::path(b) / f)) << f;
    EXPECT_EQ(Slurp(fs::path(a) / f), Slurp(fs::path(b) / f)) << f;
  }
  EXPECT_NE(Slurp(fs::path(a) / "manifest.json"), Slurp(fs::path(c) / "manifest.json"));
}

// Issue 25: a query's twin is not under its own camera (the pair is in two scenes), the cameras
// draw people as the scenarios show them, and every chip has its frame's colour.
TEST(ReidDataset, LookAlikesAreInDifferentScenesAndEveryChipHasItsFrameColour) {
  for (const std::string mode : {"apart", "same-scene"}) {
    const std::string dir = testing::FreshDir("apart_" + mode);
    auto o = testing::TinyOptions(dir);
    o.lookalikes = mode;
    GenerateReidDataset(o);
    const auto m = nlohmann::json::parse(Slurp(fs::path(dir) / "manifest.json"));
    EXPECT_EQ(m["options"]["lookalikes"], mode);
    EXPECT_EQ(m["options"]["camera_draw"], "scenarios");
    std::map<int, int> group;
    for (const auto& p : m["identities"]) group[p["id"].get<int>()] = p["group"].get<int>();
    ASSERT_EQ(m["lookalike_pairs"].size(), 2u);
    for (const auto& pair : m["lookalike_pairs"]) {
      const int a = pair[0].get<int>(), b = pair[1].get<int>();
      if (mode == "apart") EXPECT_NE(group[a], group[b]) << a << " and " << b;
      else EXPECT_EQ(group[a], group[b]) << a << " and " << b;
    }
    for (const auto& c : m["cameras"]) {
      EXPECT_GE(c["person_height_px"].get<double>(), 12) << c.dump();
      EXPECT_LE(c["person_height_px"].get<double>(), 72) << c.dump();
    }
    if (mode != "apart") continue;
    const auto colours = ReadFrameColours(dir);
    size_t images = 0;
    for (const char* split : {kTrainDir, kGalleryDir, kQueryDir})
      for (const auto& im : ReadMarketSplit(dir, split)) {
        ++images;
        const auto it = colours.find(fs::path(im.path).filename().string());
        ASSERT_NE(it, colours.end()) << im.path;
        for (int c = 0; c < 3; ++c) EXPECT_GT(it->second[c], 10) << im.path;  // a lit ground
      }
    EXPECT_EQ(colours.size(), images);
  }
}

TEST(ReidDataset, ThePersonHeightsFollowTheScenariosQuantiles) {
  EXPECT_DOUBLE_EQ(PersonHeightAtQuantile_px(0), 12);
  EXPECT_DOUBLE_EQ(PersonHeightAtQuantile_px(0.5), 37);
  EXPECT_DOUBLE_EQ(PersonHeightAtQuantile_px(1), 72);
  double last = 0;
  for (int i = 0; i <= 100; ++i) {
    const double h = PersonHeightAtQuantile_px(i / 100.0);
    EXPECT_GE(h, last);
    last = h;
  }
  // Most of the mass where the scenarios' people are: 5 % under 18 px, 80 % in 18-48 px.
  EXPECT_NEAR(PersonHeightAtQuantile_px(0.05), 18, 1e-9);
  EXPECT_NEAR(PersonHeightAtQuantile_px(0.90), 48, 1e-9);
}

TEST(FrameColours, BadRowsNameTheFileLineFieldAndRule) {
  const std::string dir = testing::FreshDir("colours");
  WriteFrameColours(dir, {{"b.jpg", cv::Scalar(1, 2, 3)}, {"a.jpg", cv::Scalar(10.5, 20, 30)}});
  const auto ok = ReadFrameColours(dir);
  ASSERT_EQ(ok.size(), 2u);
  EXPECT_DOUBLE_EQ(ok.at("a.jpg")[0], 10.5);
  EXPECT_DOUBLE_EQ(ok.at("b.jpg")[2], 3);
  EXPECT_TRUE(ReadFrameColours(testing::FreshDir("no_colours")).empty());
  auto error_of = [&](const std::string& text) {
    std::ofstream(fs::path(dir) / kFrameColourFile) << text;
    try {
      ReadFrameColours(dir);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("file,r,g,b\n").find("header"), std::string::npos);
  const std::string bad = error_of("file,b,g,r\na.jpg,1,2,3\nb.jpg,1,x,3\n");
  EXPECT_NE(bad.find("frame_colour.csv:3"), std::string::npos) << bad;
  EXPECT_NE(bad.find("g"), std::string::npos) << bad;
  EXPECT_NE(bad.find("[0, 255]"), std::string::npos) << bad;
  EXPECT_NE(error_of("file,b,g,r\na.jpg,1,2,3\na.jpg,1,2,3\n").find("repeat"), std::string::npos);
  EXPECT_NE(error_of("file,b,g,r\na.jpg,1,2,300\n").find("300"), std::string::npos);
  EXPECT_NE(error_of("file,b,g,r\na.jpg,1,2\n").find("4 fields"), std::string::npos);
}

// A test set cut from a user's own sequences: the thirds are cameras, people only by default,
// identities under one third dropped, one query per identity and third, frame colours written.
TEST(SequenceChips, CutsTheTruthOfASequenceIntoTheMarketLayout) {
  const fs::path seq = fs::path(testing::FreshDir("seq_chips_in")) / "s1";
  fs::create_directories(seq / "img1");
  fs::create_directories(seq / "gt");
  std::ofstream(seq / "seqinfo.ini") << "[Sequence]\nname=s1\nimDir=img1\nframeRate=5\nseqLength=30\n"
                                        "imWidth=160\nimHeight=120\nimExt=.jpg\n";
  std::ofstream gt(seq / "gt" / "gt.txt");
  for (int f = 1; f <= 30; ++f) {
    cv::Mat img(120, 160, CV_8UC3, cv::Scalar(60 + f, 90, 70));
    const int x = 10 + 3 * f;
    img(cv::Rect(x, 30, 8, 20)).setTo(cv::Scalar(0, 0, 200));
    img(cv::Rect(x, 70, 8, 20)).setTo(cv::Scalar(200, 0, 0));
    cv::imwrite((seq / "img1" / cv::format("%06d.jpg", f)).string(), img);
    gt << f << ",1," << x << ",30,8,20,1,1,1\n" << f << ",2," << x << ",70,8,20,1,1,1\n";
    if (f <= 10) gt << f << ",3,100,10,8,20,1,1,1\n";          // a person of the first third only
    gt << f << ",4,120,90,20,16,1,3,1\n";                        // a vehicle
    gt << f << ",5,60,5,4,6,1,1,1\n";                            // too small
  }
  gt.close();
  const std::string out = testing::FreshDir("seq_chips_out");
  SequenceChipsOptions o;
  o.sequences = {seq.string()};
  o.out_dir = out;
  o.chips_per_camera = 3;
  const SequenceChipsSummary s = CutSequenceChips(o);
  EXPECT_EQ(s.identities, 2);
  EXPECT_EQ(s.dropped_identities, 1);
  EXPECT_EQ(s.query_chips, 6);    // 2 identities x 3 thirds
  EXPECT_EQ(s.gallery_chips, 12);
  const auto query = ReadMarketSplit(out, kQueryDir), gallery = ReadMarketSplit(out, kGalleryDir);
  EXPECT_TRUE(ReadMarketSplit(out, kTrainDir).empty());
  ASSERT_EQ(query.size(), 6u);
  std::set<std::pair<int, int>> seen;
  for (const auto& q : query) seen.insert({q.name.identity, q.name.camera});
  EXPECT_EQ(seen.size(), 6u);
  const cv::Mat chip = cv::imread(query.front().path);
  EXPECT_EQ(chip.size(), cv::Size(100, 100));
  EXPECT_EQ(ReadFrameColours(out).size(), query.size() + gallery.size());
  const auto m = nlohmann::json::parse(Slurp(fs::path(out) / "manifest.json"));
  EXPECT_EQ(m["format"], "skytrack-reid-sequences-1");
  EXPECT_EQ(m["cameras"].size(), 3u);
  o.vehicles = true;
  EXPECT_EQ(CutSequenceChips(o).identities, 3);
  o.sequences = {(fs::path(out) / "missing").string()};
  EXPECT_THROW(CutSequenceChips(o), InputError);
  o.cameras = 1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--cameras: 1: must be in [2, 9]");
}

TEST(ReidDataset, BadOptionsNameTheField) {
  auto o = testing::TinyOptions(testing::FreshDir("bad"));
  o.cameras = 1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--cameras: 1: must be in [2, 9]");
  EXPECT_THROW(GenerateReidDataset(o), InputError);
  o.cameras = 3;
  o.looks = "fancy";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--looks: \"fancy\": must be basic or rich");
  o.looks = "rich";
  o.camera_draw = "uniform";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--camera-draw: \"uniform\": must be scenarios or log-uniform");
  o.camera_draw = "log-uniform";
  o.lookalikes = "together";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--lookalikes: \"together\": must be apart or same-scene");
}

}  // namespace
}  // namespace skytrack::learn
