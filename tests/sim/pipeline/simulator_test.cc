// The whole simulator: truth known answer (half behind a wall), determinism, missing meshes,
// --no-images, and an end-to-end `skytrack simulate` run at low resolution.
#include "geometry/misb0601.h"
#include "sim/pipeline/simulator.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "core/error.h"
#include "core/mot_io.h"
#include "geometry/geodesy.h"
#include "geometry/metadata.h"
#include "scenario/load.h"
#include "sim/flight/flight.h"

namespace skytrack::sim::pipeline {
namespace {
namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("skytrack_sim_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

scenario::Scenario Small() {
  scenario::Scenario s;
  s.name = "small";
  s.assets_dir = SKYTRACK_SCENES_DIR;
  s.origin = {47.0, 8.0, 400};
  s.frame_count = 6;
  s.image = {320, 180};
  s.terrain.size_m = {300, 300};
  scenario::EntitySpec a;
  a.id = "a";
  a.appearance.shirt = {0.05, 0.05, 0.05};
  a.waypoints = {{{-8, 0}, {}, {}, 0}, {{8, 0}, {}, {}, 0}};
  scenario::EntitySpec b = a;
  b.id = "b";
  b.appearance.shirt = {0.9, 0.9, 0.9};
  b.waypoints = {{{0, -6}, {}, {}, 0}, {{0, 8}, {}, {}, 0}};
  scenario::EntitySpec car;
  car.id = "car";
  car.kind = scenario::EntityKind::kVehicle;
  car.target = false;
  car.waypoints = {{{-20, -10}, {}, {}, 0}, {{40, -10}, {}, {}, 0}};
  s.entities = {a, b, car};
  for (auto& e : s.entities) {
    e.mesh = scenario::DefaultMesh(e.kind);
    e.speed_mps = scenario::DefaultSpeed(e.kind);
  }
  s.platform.radius_m = 250;
  s.platform.altitude_m = 200;
  s.gimbal.stare_point_m = {0, 0, 0};
  s.camera.hfov_deg = 10;
  s.detector.clutter_per_frame = 1.0;
  return s;
}

// A person seen from the east with a wall whose edge lies on the sight line through the
// person's vertical centre line: the wall hides one side of a left-right symmetric figure.
TEST(SimulatorTest, EntityHalfBehindWallHasVisibilityOneHalf) {
  scenario::Scenario s = Small();
  s.frame_count = 1;
  s.entities.resize(1);
  s.entities[0].waypoints = {{{0, 0}, {}, {}, 0}};  // stands still, facing east (the camera)
  s.platform.initial_phase_deg = 0;                   // aircraft due east of the centre
  s.platform.radius_m = 300;
  s.platform.altitude_m = 100;
  s.gimbal.stare_point_m = {0, 0, 0.9};
  s.camera.hfov_deg = 2;
  scenario::OccluderSpec wall;
  wall.id = "wall";
  wall.kind = scenario::OccluderKind::kWall;
  wall.mesh = scenario::DefaultMesh(wall.kind);
  wall.position_m = {2, -3};  // spans north -6 .. 0: its end is on the plane north = 0
  wall.size_m = {0.2, 6, 4};
  s.occluders.push_back(wall);
  Simulator sim(ApplyOverrides(s, {}), false);
  const SimFrame f = sim.Next();
  ASSERT_EQ(f.truth.size(), 1u);
  const EntityTruth& t = f.truth[0];
  EXPECT_GT(t.silhouette_px, 300) << "the person is large in the image";
  EXPECT_NEAR(t.visibility, 0.5, 0.06) << t.visible_px << " of " << t.silhouette_px;
  RecordProperty("visibility", std::to_string(t.visibility));
  EXPECT_NEAR(t.visible_box.w_px / t.full_box.w_px, 0.5, 0.15);
  EXPECT_NEAR(t.visible_box.h_px, t.full_box.h_px, 1.0);
  ASSERT_EQ(f.gt.size(), 1u);
  EXPECT_DOUBLE_EQ(f.gt[0].box.w_px, t.full_box.w_px) << "gt carries the full box";
  EXPECT_DOUBLE_EQ(f.gt[0].visibility, t.visibility);

  // Without the wall the same person is fully visible.
  s.occluders.clear();
  Simulator open(ApplyOverrides(s, {}), false);
  const SimFrame g = open.Next();
  ASSERT_EQ(g.truth.size(), 1u);
  EXPECT_DOUBLE_EQ(g.truth[0].visibility, 1.0);
  EXPECT_NEAR(double(g.truth[0].silhouette_px), double(t.silhouette_px), 0.02 * t.silhouette_px);
}

TEST(SimulatorTest, HiddenAndOutOfViewEntitiesAreNotInGroundTruth) {
  scenario::Scenario s = Small();
  s.frame_count = 1;
  // b far outside the view; a inside a building.
  s.entities[1].waypoints = {{{120, 120}, {}, {}, 0}};
  s.entities.resize(2);
  s.entities[0].waypoints = {{{0, 0}, {}, {}, 0}};
  scenario::OccluderSpec house;
  house.id = "house";
  house.mesh = scenario::DefaultMesh(house.kind);
  house.position_m = {0, 0};
  house.size_m = {8, 8, 6};
  s.occluders.push_back(house);
  Simulator sim(ApplyOverrides(s, {}), false);
  const SimFrame f = sim.Next();
  EXPECT_TRUE(f.gt.empty());
  EXPECT_TRUE(f.detections.size() <= 3u) << "only clutter";
}

TEST(SimulatorTest, SameSeedGivesByteIdenticalFilesOtherSeedOtherDetections) {
  const scenario::Scenario s = Small();
  scenario::EventSpec noise;
  noise.kind = scenario::EventKind::kSensorNoise;
  noise.first_frame = 2;
  noise.last_frame = 3;
  noise.noise_sigma = 5;
  scenario::Scenario sn = s;
  sn.events.push_back(noise);
  const fs::path a = TempDir("det_a"), b = TempDir("det_b"), c = TempDir("det_c");
  SimulateToDirectory(sn, {}, a.string());
  SimulateToDirectory(sn, {}, b.string());
  SimulateOptions other;
  other.seed = 77;
  SimulateToDirectory(sn, other, c.string());
  std::vector<std::string> files = {"seqinfo.ini", "gt/gt.txt", "det/det.txt", "metadata.csv",
                                    "metadata.klv", "events.csv", "scenario.resolved.yaml"};
  for (int k = 1; k <= 6; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "img1/%06d.jpg", k);
    files.push_back(name);
  }
  for (const auto& f : files) {
    ASSERT_TRUE(fs::exists(a / f)) << f;
    EXPECT_EQ(ReadFile(a / f), ReadFile(b / f)) << f << " differs between identical runs";
  }
  EXPECT_NE(ReadFile(a / "det/det.txt"), ReadFile(c / "det/det.txt"));
  EXPECT_EQ(ReadFile(a / "gt/gt.txt"), ReadFile(c / "gt/gt.txt")) << "truth does not depend on the seed";
  EXPECT_NE(ReadFile(a / "img1/000002.jpg"), ReadFile(c / "img1/000002.jpg")) << "noise is seeded";
  EXPECT_EQ(ReadFile(a / "img1/000001.jpg"), ReadFile(c / "img1/000001.jpg"));
  // The written files parse and agree with each other.
  const SequenceInfo info = ReadSequenceInfo((a / "seqinfo.ini").string());
  EXPECT_EQ(info.length_frames, 6);
  EXPECT_EQ(info.image_width_px, 320);
  const std::vector<FrameMetadata> md = ReadMetadata((a / "metadata.csv").string());
  EXPECT_EQ(md.size(), 6u);
  // metadata.klv: one ST 0601 packet per frame, in order, decoding to the CSV's values within
  // each mapping's step (the tightest used here: about 2e-8 deg for the int32 angles).
  int failed = -1;
  const auto packets = geometry::misb0601::DecodeStream(ReadFile(a / "metadata.klv"), &failed);
  EXPECT_EQ(failed, 0);
  ASSERT_EQ(packets.size(), md.size());
  for (size_t i = 0; i < md.size(); ++i) {
    const FrameMetadata& k = packets[i].metadata;
    EXPECT_EQ(k.precision_time_stamp_us, md[i].precision_time_stamp_us) << i;
    EXPECT_NEAR(k.sensor_latitude_deg, md[i].sensor_latitude_deg, 1e-7) << i;
    EXPECT_NEAR(k.sensor_longitude_deg, md[i].sensor_longitude_deg, 1e-7) << i;
    EXPECT_NEAR(k.sensor_true_altitude_m, md[i].sensor_true_altitude_m, 0.2) << i;
    EXPECT_NEAR(k.platform_heading_deg, md[i].platform_heading_deg, 0.01) << i;
    EXPECT_NEAR(k.sensor_hfov_deg, md[i].sensor_hfov_deg, 0.002) << i;
    EXPECT_NEAR(k.sensor_relative_elevation_deg, md[i].sensor_relative_elevation_deg, 1e-6) << i;
    EXPECT_NEAR(k.frame_center_latitude_deg, md[i].frame_center_latitude_deg, 1e-7) << i;
    EXPECT_NEAR(k.slant_range_m, md[i].slant_range_m, 0.01) << i;
  }
  const auto gt = ReadGroundTruth((a / "gt/gt.txt").string());
  EXPECT_GE(gt.size(), 12u) << "both walkers in view in every frame";
  for (const auto& g : gt) {
    EXPECT_GT(g.visibility, 0.0);
    EXPECT_LE(g.visibility, 1.0);
    EXPECT_EQ(g.consider, g.id != 3);
  }
}

TEST(SimulatorTest, NoImagesKeepsTruthAndDetections) {
  const scenario::Scenario s = Small();
  const fs::path a = TempDir("img_on"), b = TempDir("img_off");
  SimulateToDirectory(s, {}, a.string());
  fs::create_directories(b / "img1");
  std::ofstream(b / "img1" / "000009.jpg") << "stale";
  SimulateOptions o;
  o.write_images = false;
  SimulateToDirectory(s, o, b.string());
  EXPECT_EQ(ReadFile(a / "gt/gt.txt"), ReadFile(b / "gt/gt.txt"));
  EXPECT_EQ(ReadFile(a / "det/det.txt"), ReadFile(b / "det/det.txt"));
  EXPECT_EQ(ReadFile(a / "metadata.csv"), ReadFile(b / "metadata.csv"));
  EXPECT_EQ(ReadFile(a / "events.csv"), ReadFile(b / "events.csv"));
  EXPECT_FALSE(fs::exists(b / "img1" / "000009.jpg")) << "stale frames removed";
  EXPECT_FALSE(fs::exists(b / "img1" / "000001.jpg"));
}

TEST(SimulatorTest, OnFrameSeesEveryFrameWithItsImageAndTheDetectionsLinkedToEntities) {
  const scenario::Scenario s = Small();
  const fs::path a = TempDir("observer_off"), b = TempDir("observer_on");
  SimulateOptions plain;
  plain.write_images = false;
  SimulateToDirectory(s, plain, a.string());
  SimulateOptions o = plain;
  o.render_colour = true;  // a colour pass for the observer, still no img1/
  std::vector<Detection> seen;
  int frames = 0, linked = 0;
  o.on_frame = [&](const SimFrame& f) {
    ++frames;
    EXPECT_EQ(f.frame, frames);
    EXPECT_EQ(f.rgb.cols, 320) << "the colour pass runs for the observer";
    ASSERT_EQ(f.detection_entities.size(), f.detections.size());
    for (size_t i = 0; i < f.detections.size(); ++i) {
      seen.push_back(f.detections[i]);
      const int id = f.detection_entities[i];
      if (id == 0) continue;
      ++linked;
      bool in_gt = false;  // a true detection's entity shows in the frame's truth
      for (const GroundTruthBox& g : f.gt) in_gt = in_gt || (g.id == id && g.consider);
      EXPECT_TRUE(in_gt) << "frame " << f.frame << " entity " << id;
    }
  };
  SimulateToDirectory(s, o, b.string());
  EXPECT_EQ(frames, 6);
  EXPECT_GT(linked, 0);
  EXPECT_FALSE(fs::exists(b / "img1"));
  EXPECT_EQ(ReadFile(a / "det/det.txt"), ReadFile(b / "det/det.txt"));
  EXPECT_EQ(ReadFile(a / "gt/gt.txt"), ReadFile(b / "gt/gt.txt"));
  const auto det = ReadDetections((b / "det/det.txt").string());
  ASSERT_EQ(det.size(), seen.size()) << "the observer sees det.txt's rows, in order";
  for (size_t i = 0; i < det.size(); ++i) {
    EXPECT_EQ(det[i].frame, seen[i].frame);
    EXPECT_EQ(det[i].box.x_px, seen[i].box.x_px);
  }
}

TEST(SimulatorTest, EglBackendGivesTheSameTruth) {
  const scenario::Scenario s = Small();
  const fs::path a = TempDir("osmesa"), b = TempDir("egl");
  SimulateOptions o;
  o.write_images = false;
  SimulateToDirectory(s, o, a.string());
  o.backend = render::RenderBackend::kEgl;
  try {
    SimulateToDirectory(s, o, b.string());
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "EGL backend unavailable here: " << e.what();
  }
  EXPECT_EQ(ReadFile(a / "gt/gt.txt"), ReadFile(b / "gt/gt.txt"));
  EXPECT_EQ(ReadFile(a / "det/det.txt"), ReadFile(b / "det/det.txt"));
}

// Metadata agrees with the rendered view on rolling hills: the frame centre lies on the Bullet
// terrain, projects to the image centre through the metadata's own camera, and the slant range
// is the distance to it.
TEST(SimulatorTest, MetadataFrameCentreIsOnTheTerrainAtTheImageCentre) {
  scenario::Scenario s = Small();
  s.terrain.kind = scenario::TerrainKind::kHeightField;
  s.terrain.hill_amplitude_m = 8;
  s.terrain.hill_wavelength_m = 80;
  s.gimbal.stare_point_m = {30, -20, 0};
  s.frame_count = 5;
  Simulator sim(ApplyOverrides(s, {}), false);
  const geometry::LocalFrame frame(s.origin.latitude_deg, s.origin.longitude_deg, s.origin.altitude_m);
  for (int k = 1; k <= 5; ++k) {
    const SimFrame f = sim.Next();
    const FrameMetadata& md = f.metadata;
    const Eigen::Vector3d c_W = frame.ToEnu(md.frame_center_latitude_deg, md.frame_center_longitude_deg,
                                            md.frame_center_elevation_m);
    EXPECT_NEAR(c_W.z(), sim.world().TerrainHeight_m(c_W.x(), c_W.y()), 0.02);
    EXPECT_GT(std::abs(c_W.z()), 0.1) << "a hill, not the plane z = 0";
    const geometry::PinholeCamera cam = geometry::CameraFromMetadata(md, frame, 320, 180);
    Eigen::Vector2d uv;
    ASSERT_TRUE(cam.Project(c_W, &uv));
    EXPECT_NEAR(uv.x(), 160.0, 0.05);
    EXPECT_NEAR(uv.y(), 90.0, 0.05);
    EXPECT_NEAR((c_W - cam.pose().p_WC).norm(), md.slant_range_m, 0.01);
  }
}

// The simulator flies sim/flight's rig (flight.h), lever arm included: with the camera 3 m
// forward, 1.5 m right and 2 m below the aircraft's reference point (body frame), every metadata
// row is the one sim/flight's FlightModel / StepToFrame / View give, the sensor sits at
// p_W + R_WB lever_arm_B, the stare point stays at the image centre, and the rows differ from
// those of the zero lever arm by that offset.
TEST(SimulatorTest, CameraLeverArmMovesTheCameraAsTheFlightModelSays) {
  scenario::Scenario s = Small();
  s.gimbal.stare_point_m = {10, -5, 0};
  s.frame_count = 8;
  s = ApplyOverrides(s, {});
  const Eigen::Vector3d lever_B(3.0, 1.5, 2.0);
  Simulator with_arm(s, false, render::RenderBackend::kOsMesa, lever_B);
  Simulator without_arm(s, false);
  flight::FlightModel fm(s);
  fm.lever_arm_B = lever_B;
  flight::FlightState fs = flight::InitialFlightState(fm, std::nullopt);
  const geometry::LocalFrame frame(s.origin.latitude_deg, s.origin.longitude_deg, s.origin.altitude_m);
  for (int k = 1; k <= s.frame_count; ++k) {
    SCOPED_TRACE(testing::Message() << "frame " << k);
    if (k > 1) flight::StepToFrame(fm, std::nullopt, &fs, k);
    const flight::FrameView v = flight::View(fm, fs, k, nullptr, flight::FlatGround());
    const FrameMetadata md = with_arm.Next().metadata;
    const FrameMetadata md0 = without_arm.Next().metadata;
    // The same rig: identical rows (the frame centre by a Bullet ray test against the plane).
    EXPECT_EQ(md.precision_time_stamp_us, v.metadata.precision_time_stamp_us);
    EXPECT_EQ(md.platform_heading_deg, v.metadata.platform_heading_deg);
    EXPECT_EQ(md.sensor_latitude_deg, v.metadata.sensor_latitude_deg);
    EXPECT_EQ(md.sensor_longitude_deg, v.metadata.sensor_longitude_deg);
    EXPECT_EQ(md.sensor_true_altitude_m, v.metadata.sensor_true_altitude_m);
    EXPECT_EQ(md.sensor_relative_azimuth_deg, v.metadata.sensor_relative_azimuth_deg);
    EXPECT_EQ(md.sensor_relative_elevation_deg, v.metadata.sensor_relative_elevation_deg);
    EXPECT_NEAR(md.slant_range_m, v.metadata.slant_range_m, 1e-3);  // Bullet casts in float
    // The camera is at p_W + R_WB lever_arm_B, the zero-arm camera at p_W.
    const Eigen::Matrix3d R_WB = geometry::BodyRotation_WB(flight::AttitudeOf(fs.platform));
    const Eigen::Vector3d p_WC = frame.ToEnu(md.sensor_latitude_deg, md.sensor_longitude_deg,
                                             md.sensor_true_altitude_m);
    const Eigen::Vector3d p0_WC = frame.ToEnu(md0.sensor_latitude_deg, md0.sensor_longitude_deg,
                                              md0.sensor_true_altitude_m);
    EXPECT_LT((p_WC - (fs.platform.p_W + R_WB * lever_B)).norm(), 1e-5);
    EXPECT_LT((p0_WC - fs.platform.p_W).norm(), 1e-5);
    EXPECT_NEAR((p_WC - p0_WC).norm(), lever_B.norm(), 1e-5);
    // The gimbal aims from the offset camera: the stare point is at the image centre of the
    // metadata's own camera, and the pointing differs from the zero-arm one.
    const geometry::PinholeCamera cam = geometry::CameraFromMetadata(md, frame, 320, 180);
    EXPECT_LT((cam.pose().p_WC - p_WC).norm(), 1e-6);
    Eigen::Vector2d uv;
    ASSERT_TRUE(cam.Project(Eigen::Vector3d(10, -5, 0), &uv));
    EXPECT_NEAR(uv.x(), 160.0, 0.05);
    EXPECT_NEAR(uv.y(), 90.0, 0.05);
    EXPECT_NE(md.sensor_relative_elevation_deg, md0.sensor_relative_elevation_deg);
  }
}

TEST(SimulatorTest, MissingMeshIsAnErrorNamingTheFile) {
  scenario::Scenario s = Small();
  s.entities[0].mesh = "no_such_walker.gltf";
  try {
    Simulator sim(s, false);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_walker.gltf"), std::string::npos) << e.what();
  }
}

// Runs the skytrack binary; returns its exit code and captures stdout+stderr.
int RunSkytrack(const std::string& args, std::string* output) {
  // One log per test and process: ctest runs these tests in parallel, other checkouts too.
  const fs::path log =
      fs::temp_directory_path() /
      ("skytrack_sim_test_cli_" +
       std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
       std::to_string(::getpid()) + ".log");
  const std::string cmd = std::string(SKYTRACK_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  *output = ReadFile(log);
  fs::remove(log);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(SimulateCommandTest, EndToEndLowResolution) {
  const fs::path dir = TempDir("cli");
  const fs::path yaml = dir / "walkers.yaml";
  std::ofstream(yaml) << "origin: {latitude_deg: 47.0, longitude_deg: 8.0, altitude_m: 400}\n"
                         "assets_dir: " SKYTRACK_SCENES_DIR "\n"
                         "frame_count: 50\n"
                         "entities:\n"
                         "  - id: a\n"
                         "    waypoints: [{position_m: [-5, 0]}, {position_m: [5, 0]}]\n"
                         "  - id: b\n"
                         "    kind: runner\n"
                         "    waypoints: [{position_m: [0, -5]}, {position_m: [0, 5]}]\n"
                         "camera: {hfov_deg: 8}\n";
  std::string out;
  const fs::path seq = dir / "seq";
  ASSERT_EQ(RunSkytrack("simulate " + yaml.string() + " --out " + seq.string() +
                            " --frames 4 --width 160 --height 96 --seed 5", &out), 0) << out;
  const SequenceInfo info = ReadSequenceInfo((seq / "seqinfo.ini").string());
  EXPECT_EQ(info.length_frames, 4);
  EXPECT_EQ(info.image_width_px, 160);
  EXPECT_EQ(info.image_height_px, 96);
  EXPECT_TRUE(fs::exists(seq / "img1" / "000004.jpg"));
  EXPECT_FALSE(fs::exists(seq / "img1" / "000005.jpg"));
  EXPECT_EQ(ReadMetadata((seq / "metadata.csv").string()).size(), 4u);
  EXPECT_FALSE(ReadGroundTruth((seq / "gt/gt.txt").string()).empty());
  EXPECT_NO_THROW(ReadEvents((seq / "events.csv").string()));
  // The resolved scenario records the overrides and loads again.
  const scenario::Scenario resolved = scenario::LoadScenario((seq / "scenario.resolved.yaml").string());
  EXPECT_EQ(resolved.frame_count, 4);
  EXPECT_EQ(resolved.seed, 5u);
  EXPECT_EQ(resolved.image.width_px, 160);
  EXPECT_EQ(out.find("\r"), std::string::npos) << "no progress line when not a terminal";

  // Bad input: exit 2 with a message naming the problem.
  const fs::path bad = dir / "bad.yaml";
  std::ofstream(bad) << "origin: {latitude_deg: 47.0, longitude_deg: 8.0}\n"
                        "assets_dir: " SKYTRACK_SCENES_DIR "\n"
                        "entities:\n"
                        "  - id: a\n"
                        "    mesh: missing_person.gltf\n"
                        "    waypoints: [{position_m: [0, 0]}]\n";
  EXPECT_EQ(RunSkytrack("simulate " + bad.string() + " --out " + (dir / "bad").string(), &out), 2);
  EXPECT_NE(out.find("missing_person.gltf"), std::string::npos) << out;
  EXPECT_EQ(RunSkytrack("simulate " + yaml.string() + " --out " + (dir / "x").string() +
                            " --renderer vulkan", &out), 2);
}


// ---- Bad paths, failed writes, reruns: never a half-written sequence ----

TEST(SimulateToDirectoryTest, AFileWhereAFolderBelongsIsAnErrorNamingIt) {
  const fs::path dir = TempDir("img1_file");
  std::ofstream(dir / "img1") << "x\n";
  SimulateOptions o;
  o.frames = 2;
  try {
    SimulateToDirectory(Small(), o, dir.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "img1").string() +
                                         ": error: exists and is not a folder (the sequence "
                                         "directory needs it as a folder)");
  }
}

TEST(SimulateToDirectoryTest, ARerunReplacesEveryFileAndLeavesNoTemporaries) {
  const fs::path dir = TempDir("rerun");
  SimulateOptions o;
  o.frames = 3;
  SimulateToDirectory(Small(), o, dir.string());
  o.frames = 2;
  SimulateToDirectory(Small(), o, dir.string());
  EXPECT_EQ(ReadSequenceInfo((dir / "seqinfo.ini").string()).length_frames, 2);
  EXPECT_FALSE(fs::exists(dir / "img1" / "000003.jpg"));
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

// A rewrite that fails part-way leaves no seqinfo.ini: the old gt.txt is never beside a new
// seqinfo.ini, and a directory without seqinfo.ini is not a sequence to any reader.
TEST(SimulateToDirectoryTest, AFailedRewriteLeavesNoSeqinfoBesideOldFiles) {
  const fs::path dir = TempDir("failed_rewrite");
  SimulateOptions o;
  o.frames = 2;
  o.write_images = false;
  SimulateToDirectory(Small(), o, dir.string());
  ASSERT_TRUE(fs::exists(dir / "seqinfo.ini"));
  fs::remove(dir / "scenario.resolved.yaml");
  fs::create_directories(dir / "scenario.resolved.yaml");  // cannot be replaced by a file
  EXPECT_THROW(SimulateToDirectory(Small(), o, dir.string()), InputError);
  EXPECT_FALSE(fs::exists(dir / "seqinfo.ini"));
  EXPECT_FALSE(fs::exists(dir / "gt" / "gt.txt"));
  EXPECT_FALSE(fs::exists(dir / "events.csv"));
}

TEST(SimulateCommandTest, BadOptionsAndPathsAreExitTwoWithReadableMessages) {
  const fs::path dir = TempDir("cli_bad");
  const fs::path yaml = dir / "walkers.yaml";
  std::ofstream(yaml) << "origin: {latitude_deg: 47.0, longitude_deg: 8.0, altitude_m: 400}\n"
                         "assets_dir: " SKYTRACK_SCENES_DIR "\n"
                         "frame_count: 5\n"
                         "entities:\n"
                         "  - id: a\n"
                         "    waypoints: [{position_m: [-5, 0]}, {position_m: [5, 0]}]\n";
  std::string out;
  EXPECT_EQ(RunSkytrack("simulate " + yaml.string() + " --out " + (dir / "s").string() + " --frames 0", &out), 2);
  EXPECT_NE(out.find("--frames: 0: must be an integer in [1, 1000000]"), std::string::npos) << out;
  EXPECT_EQ(RunSkytrack("simulate " + yaml.string() + " --out " + (dir / "s").string() + " --width 100000", &out), 2);
  EXPECT_NE(out.find("--width: 100000: must be an integer in [16, 8192]"), std::string::npos) << out;
  EXPECT_EQ(RunSkytrack("simulate " + yaml.string() + " --out " + (dir / "s").string() + " --seed -3", &out), 2);
  EXPECT_NE(out.find("--seed: -3: must be an integer in [0, "), std::string::npos) << out;
  fs::create_directories(dir / "f");
  std::ofstream(dir / "f" / "img1") << "x\n";
  EXPECT_EQ(RunSkytrack("simulate " + yaml.string() + " --out " + (dir / "f").string() +
                            " --frames 2 --width 64 --height 48", &out), 2);
  EXPECT_NE(out.find((dir / "f" / "img1").string() + ": error: exists and is not a folder"),
            std::string::npos)
      << out;
}


// `simulate` killed at several moments over an earlier complete sequence: whatever is left is
// either one complete sequence (seqinfo.ini, and every file agreeing with it) or a directory
// without seqinfo.ini; no file under its final name is ever cut (JPEGs end with FF D9).
TEST(SimulateCommandTest, AKilledSimulationNeverLeavesACutFileOrAMixedSequence) {
  const fs::path dir = TempDir("killed");
  const fs::path yaml = dir / "walkers.yaml";
  std::ofstream(yaml) << "origin: {latitude_deg: 47.0, longitude_deg: 8.0, altitude_m: 400}\n"
                         "assets_dir: " SKYTRACK_SCENES_DIR "\n"
                         "frame_count: 400\n"
                         "entities:\n"
                         "  - id: a\n"
                         "    waypoints: [{position_m: [-5, 0]}, {position_m: [5, 0]}]\n"
                         "camera: {hfov_deg: 8}\n";
  const fs::path seq = dir / "seq";
  std::string out;
  for (const char* after_s : {"0.3", "1", "2"}) {
    ASSERT_EQ(RunSkytrack("simulate " + yaml.string() + " --out " + seq.string() +
                              " --frames 3 --width 160 --height 96", &out), 0) << out;
    const std::string cmd = "timeout -s KILL " + std::string(after_s) + " " + SKYTRACK_BINARY +
                            " simulate " + yaml.string() + " --out " + seq.string() +
                            " --width 160 --height 96 >/dev/null 2>&1";
    (void)std::system(cmd.c_str());
    if (fs::exists(seq / "seqinfo.ini")) {
      const int n = ReadSequenceInfo((seq / "seqinfo.ini").string()).length_frames;
      EXPECT_TRUE(n == 3 || n == 400) << n;
      EXPECT_EQ(ReadMetadata((seq / "metadata.csv").string()).size(), static_cast<size_t>(n));
      const auto gt = ReadGroundTruth((seq / "gt" / "gt.txt").string());
      for (const auto& g : gt) EXPECT_LE(g.frame, n);
      EXPECT_NO_THROW(ReadDetections((seq / "det" / "det.txt").string()));
      for (const auto& e : ReadEvents((seq / "events.csv").string())) EXPECT_LE(e.last_frame, n);
    }
    // Whatever text file is there is whole (it would fail to parse if cut inside a row).
    if (fs::exists(seq / "gt" / "gt.txt")) {
      EXPECT_NO_THROW(ReadGroundTruth((seq / "gt" / "gt.txt").string()));
    }
    if (fs::exists(seq / "det" / "det.txt")) {
      EXPECT_NO_THROW(ReadDetections((seq / "det" / "det.txt").string()));
    }
    if (fs::exists(seq / "metadata.csv")) {
      EXPECT_NO_THROW(ReadMetadata((seq / "metadata.csv").string()));
    }
    if (fs::exists(seq / "events.csv")) {
      EXPECT_NO_THROW(ReadEvents((seq / "events.csv").string()));
    }
    if (fs::is_directory(seq / "img1"))
      for (const auto& e : fs::directory_iterator(seq / "img1")) {
        if (e.path().extension() != ".jpg") continue;
        const std::string bytes = ReadFile(e.path());
        ASSERT_GE(bytes.size(), 2u) << e.path();
        EXPECT_EQ(bytes.substr(bytes.size() - 2), "\xff\xd9") << "cut JPEG " << e.path();
      }
  }
}

}  // namespace
}  // namespace skytrack::sim::pipeline
