// Track mode: the sensor command goes through the gimbal's lag, slew and angle limits and the
// zoom servo's range and rate; commands.csv reads back exactly and refuses bad rows.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "sim/flight/commands.h"
#include "sim/flight/flight.h"
#include "sim/flight/gimbal.h"
#include "tests/common/error_of.h"
#include "tests/sim/flight/gimbal_inputs.h"

namespace skytrack::sim::flight {
namespace {

using test_support::LevelNorthAt;

scenario::GimbalSpec TrackSpec() {
  scenario::GimbalSpec g;
  g.mode = scenario::GimbalMode::kTrack;
  g.designate = "a";
  g.stare_point_m = {0, 400, 0};
  g.follow_lag_s = 0;
  g.slew_rate_dps = 20;
  g.tilt_min_deg = -80;
  return g;
}

TEST(SensorCommand, TheGimbalStartsAtTheStarePointAndHoldsItWithoutACommand) {
  const GimbalModel m = GimbalModel::FromSpec(TrackSpec());
  const Eigen::Vector3d p(0, 0, 400);
  GimbalState s = InitialGimbalState(m, LevelNorthAt(0, p));
  EXPECT_NEAR(s.angles.elevation_deg, -45, 1e-9);  // 400 m ahead, 400 m down
  EXPECT_NEAR(s.angles.azimuth_deg, 0, 1e-9);
  Step(m, LevelNorthAt(0.1, p), &s, 0.1);
  EXPECT_NEAR(s.angles.elevation_deg, -45, 1e-9);
}

TEST(SensorCommand, TheCommandedAimIsReachedAtTheSlewRateWithinTheLimits) {
  const GimbalModel m = GimbalModel::FromSpec(TrackSpec());
  const Eigen::Vector3d p(0, 0, 400);
  GimbalState s = InitialGimbalState(m, LevelNorthAt(0, p));
  // Straight down is beyond tilt_min_deg (-80): the servo stops there, 20 deg/s on the way.
  GimbalInputs in = LevelNorthAt(0, p);
  in.follow_target_W = Eigen::Vector3d(0, 0.001, 0);
  double last = s.angles.elevation_deg;
  for (int k = 1; k <= 30; ++k) {
    in.t_s = 0.1 * k;
    Step(m, in, &s, 0.1);
    EXPECT_LE(std::fabs(s.angles.elevation_deg - last), 20 * 0.1 + 1e-9) << k;
    last = s.angles.elevation_deg;
  }
  EXPECT_NEAR(s.angles.elevation_deg, -80, 1e-9);
  // A point to the east: the pan follows at the same rate.
  in.follow_target_W = Eigen::Vector3d(400, 0, 0);
  const double pan0 = s.angles.azimuth_deg;
  in.t_s += 0.1;
  Step(m, in, &s, 0.1);
  EXPECT_NEAR(std::fabs(s.angles.azimuth_deg - pan0), 2.0, 1e-9);
}

TEST(SensorCommand, TheZoomServoKeepsItsRangeAndRate) {
  scenario::TrackControlSpec c;  // [2, 45] deg, 1.5x a second
  EXPECT_NEAR(StepZoomServo(c, 10, 5, 0.1), 10 / std::pow(1.5, 0.1), 1e-12);
  EXPECT_NEAR(StepZoomServo(c, 10, 20, 0.1), 10 * std::pow(1.5, 0.1), 1e-12);
  EXPECT_NEAR(StepZoomServo(c, 10, 10.01, 1.0), 10.01, 1e-12);  // within one step: reached
  double h = 10;
  for (int k = 0; k < 100; ++k) h = StepZoomServo(c, h, 0.6, 0.5);
  EXPECT_NEAR(h, 2, 1e-12);
  for (int k = 0; k < 100; ++k) h = StepZoomServo(c, h, 170, 0.5);
  EXPECT_NEAR(h, 45, 1e-12);
}

TEST(SensorCommand, CommandsReadBackExactly) {
  std::vector<CommandRow> rows(3);
  rows[0] = {1, 0, "waiting", 0, {}};
  rows[1] = {2, 0.2, "locked", 7, {Eigen::Vector3d(1.0 / 3, -2.5e-7, 0.9), 7.123456789012345}};
  rows[2] = {3, 0.4, "searching", 7, {Eigen::Vector3d(1, 2, 3), std::nullopt}};
  const std::string path = (std::filesystem::path(::testing::TempDir()) / "commands.csv").string();
  WriteCommands(path, rows);
  const auto back = ReadCommands(path);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_FALSE(back[0].command.aim_W);
  EXPECT_EQ(*back[1].command.aim_W, *rows[1].command.aim_W);
  EXPECT_EQ(*back[1].command.hfov_deg, *rows[1].command.hfov_deg);
  EXPECT_EQ(back[2].state, "searching");
  EXPECT_FALSE(back[2].command.hfov_deg);
  EXPECT_EQ(FormatCommands(back), FormatCommands(rows));
}

TEST(SensorCommand, BadCommandRowsNameTheLineAndField) {
  const std::string path = (std::filesystem::path(::testing::TempDir()) / "bad_commands.csv").string();
  const auto error = [&](const std::string& body) {
    std::ofstream(path) << CommandsHeader() << "\n" << body;
    return skytrack::testing::ErrorOf([&] { ReadCommands(path); });
  };
  EXPECT_EQ(error("2,0,locked,1,1,2,3,10\n"),
            path + ":2: error: frame: 2: must be 1 (one row per frame, in order)");
  EXPECT_EQ(error("1,0,steering,1,1,2,3,10\n"),
            path + ":2: error: state: steering: must be one of waiting, locked, holding, searching");
  EXPECT_EQ(error("1,0,locked,1,1,,3,10\n"),
            path + ":2: error: aim: 1,,3: give all three of aim_east_m, aim_north_m, aim_up_m or none");
  EXPECT_EQ(error("1,0,locked,1,1,2,3,200\n"), path + ":2: error: hfov_deg: 200: must be in (0, 180)");
  EXPECT_EQ(error("1,0,locked,1,1,2,nan,10\n"), path + ":2: error: aim_up_m: nan: must be a finite number");
}

}  // namespace
}  // namespace skytrack::sim::flight
