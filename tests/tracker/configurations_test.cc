// Tracker configurations: the registry, the unknown-name message, and RunTracker end to end on
// small written sequences.
#include "tracker/configurations.h"

#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "core/error.h"
#include "test_sequence_util.h"

namespace skytrack::tracker {
namespace {

using testing::Det;
using testing::FreshDir;
using testing::WriteSequence;

TEST(Configurations, TheDesignNamesAreRegistered) {
  const auto names = ListConfigurations();
  for (const char* n : {"greedy-ekf", "mht-ekf", "mht-ekf-ssd", "mht-geoekf-ssd"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    EXPECT_FALSE(DescribeConfiguration(n).empty()) << n;
    SequenceInfo info;
    info.image_width_px = 640;
    info.image_height_px = 480;
    EXPECT_NE(MakeTracker(n, info, false), nullptr) << n;
  }
}

TEST(Configurations, AnUnknownNameIsAnInputErrorListingTheValidNames) {
  try {
    MakeTracker("mht-ekf-sdd", SequenceInfo{}, false);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("mht-ekf-sdd"), std::string::npos) << m;
    for (const char* n : {"greedy-ekf", "mht-ekf", "mht-ekf-ssd", "mht-geoekf-ssd"})
      EXPECT_NE(m.find(n), std::string::npos) << m;
  }
  // RunTracker checks the name before touching the sequence.
  EXPECT_THROW(RunTracker("nope", "/does/not/exist"), InputError);
}

// Two targets moving in parallel for 40 frames.
std::vector<Detection> TwoTargets() {
  std::vector<Detection> d;
  for (int f = 1; f <= 40; ++f) {
    d.push_back(Det(f, 100 + 2.0 * f, 100));
    d.push_back(Det(f, 400 - 2.0 * f, 300));
  }
  return d;
}

TEST(Configurations, EachConfigurationTracksTwoTargetsOnAWrittenSequence) {
  const auto dir = WriteSequence(FreshDir(), 40, TwoTargets());
  for (const std::string& n : ListConfigurations()) {
    const TrackerRun run = RunTracker(n, dir.string());
    EXPECT_EQ(run.frames, 40) << n;
    std::set<int> ids;
    for (const TrackBox& t : run.tracks) ids.insert(t.id);
    EXPECT_EQ(ids.size(), 2u) << n;
    EXPECT_GE(run.tracks.size(), 70u) << n;
    EXPECT_EQ(run.stats.count("geoekf_fallback_pixel"), n == "mht-geoekf-ssd" ? 1u : 0u) << n;
    EXPECT_GT(run.tracking_fps(), 0) << n;
  }
}

TEST(Configurations, RunsAreDeterministic) {
  const auto dir = WriteSequence(FreshDir(), 40, TwoTargets());
  const TrackerRun a = RunTracker("mht-ekf-ssd", dir.string());
  const TrackerRun b = RunTracker("mht-ekf-ssd", dir.string());
  ASSERT_EQ(a.tracks.size(), b.tracks.size());
  for (size_t i = 0; i < a.tracks.size(); ++i) {
    EXPECT_EQ(a.tracks[i].id, b.tracks[i].id);
    EXPECT_EQ(a.tracks[i].box.x_px, b.tracks[i].box.x_px);
  }
}

}  // namespace
}  // namespace skytrack::tracker
