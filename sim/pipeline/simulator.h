#pragma once
// The assembled simulator: scenario -> world (Bullet) + flight (platform, gimbal, zoom) ->
// camera -> render scene -> colour and id images -> truth -> detector -> metadata, frame by
// frame; and the writer of a MOTChallenge sequence directory (docs/sequence.md).
//
// Time: frame k (1-based) is at t = (k - 1) / frame_rate_hz; the world, aircraft and gimbal are
// stepped by one frame period between frames (each with its own fixed internal step). The
// aircraft, gimbal, zoom, camera and metadata row are sim/flight's (flight.h: FlightModel,
// StepToFrame, View); this file only supplies the follow target and the terrain ray cast.
// Randomness: three generators owned by the run, each std::mt19937_64 seeded from
// std::seed_seq{seed, stream}: the detector (stream 1), the gimbal jitter (2) and the image
// noise (3). Separate streams keep det.txt the same with and without --no-images.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/types.h"
#include "geometry/camera.h"
#include "scenario/scenario.h"
#include "sim/flight/flight.h"
#include "sim/pipeline/truth.h"
#include "sim/render/renderer.h"
#include "sim/world/world.h"

namespace skytrack::sim::pipeline {

struct SimFrame;

struct SimulateOptions {
  std::optional<uint64_t> seed;          // replaces the scenario's seed
  std::optional<int> frames;             // replaces frame_count, >= 1 (events after it are
                                         // dropped, events running past it are cut)
  std::optional<int> width_px;           // replace the image size (low-resolution tests)
  std::optional<int> height_px;
  bool write_images = true;              // false: no colour pass, no JPEGs (truth still computed)
  render::RenderBackend backend = render::RenderBackend::kOsMesa;
  int jpeg_quality = 90;                 // fixed, so files repeat byte for byte
  // Called after each frame with (frame, frame_count); e.g. a terminal progress line.
  std::function<void(int, int)> progress;
  // Called with each simulated frame before its JPEG is queued, for consumers that need what the
  // sequence files do not hold (the tracklet dataset, learn/tracklets.h, cuts chips from the
  // image and links detections to entities). SimFrame::rgb is filled when the colour pass runs.
  std::function<void(const SimFrame&)> on_frame;
  // Run the colour pass even without write_images (for on_frame); no effect on any file.
  bool render_colour = false;
  // Track mode replayed open loop (`skytrack simulate --commands`): commands[k - 1] is the
  // command issued after frame k (sim/flight/commands.h), which drives the step to frame
  // k + kCommandLatencyFrames.
  // Only for a scenario in gimbal mode track; fewer rows than frames leave the later steps
  // without a command (hold). InputError when given for another mode.
  std::vector<flight::SensorCommand> commands;
};

// The scenario with the options' overrides applied and checked (scenario::ValidateScenario);
// this is what a run simulates and what scenario.resolved.yaml records. Throws InputError for a
// bad override (e.g. --frames 0).
scenario::Scenario ApplyOverrides(const scenario::Scenario& scenario, const SimulateOptions& options);

// One simulated frame.
struct SimFrame {
  int frame = 0;                         // 1-based
  double t_s = 0;
  std::vector<EntityTruth> truth;        // entities with visible pixels, id order
  std::vector<GroundTruthBox> gt;
  std::vector<Detection> detections;
  // detection_entities[i]: the gt id that detections[i] came from, 0 for clutter (det.txt has
  // no identity column; this is the link the tracklet dataset writes).
  std::vector<int> detection_entities;
  FrameMetadata metadata;
  cv::Mat rgb;                           // CV_8UC3 RGB after image effects; empty without images
  std::vector<uint32_t> ids;             // id buffer, top row first
  // For the event truth (sim/pipeline/events.h): every entity, shown or not (index = gt id - 1),
  // and the sensor without jitter.
  std::vector<EntityFrameState> entities;
  SensorState sensor;
};

class Simulator final {
 public:
  // Builds everything from an already resolved scenario (see ApplyOverrides). Throws InputError
  // for a missing or unreadable mesh (naming the file) and std::runtime_error when the renderer
  // backend cannot start.
  // camera_lever_arm_B: the camera's offset from the aircraft's reference point in the body
  // frame (flight::FlightModel::lever_arm_B; not a scenario field yet, 0 as in every scenario).
  Simulator(const scenario::Scenario& scenario, bool render_colour,
            render::RenderBackend backend = render::RenderBackend::kOsMesa,
            const Eigen::Vector3d& camera_lever_arm_B = Eigen::Vector3d::Zero());
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  int frame_count() const;
  // Frames already produced (the next one is next_frame_index() + 1).
  int frames_done() const;
  // Simulates the next frame. Throws std::logic_error after the last.
  SimFrame Next();
  // Track mode (closed loop): the next frame with the gimbal and zoom stepped towards `command`
  // (the command issued after the previous frame; unused for frame 1). std::logic_error in
  // another gimbal mode.
  SimFrame Next(const flight::SensorCommand& command);

  const scenario::Scenario& scenario() const;
  const world::WorldModel& world() const;
  const world::WorldState& world_state() const;
  const render::Renderer& renderer() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SimulateSummary {
  int frames = 0;
  size_t gt_rows = 0;
  size_t det_rows = 0;
  std::string renderer;                  // the renderer's description (GL_RENDERER | version)
};

// Simulates the scenario (with overrides) into `out_dir` (created if needed):
//   seqinfo.ini, img1/000001.jpg... (unless !write_images), gt/gt.txt, det/det.txt,
//   metadata.csv, metadata.klv (the same rows as MISB ST 0601 packets, geometry/misb0601.h),
//   events.csv (sim/pipeline/events.h), scenario.resolved.yaml.
// The files of an earlier sequence there (seqinfo.ini first) and its frame images in img1/ are
// removed before simulating; every file is written whole (core/file_io.h) and seqinfo.ini last,
// so a directory with seqinfo.ini holds one complete sequence (docs/outputs.md). A path of
// the layout that exists as a file where a folder belongs (e.g. DIR/img1) or a failed write
// throws InputError naming it. Same scenario and seed give byte-identical files.
SimulateSummary SimulateToDirectory(const scenario::Scenario& scenario,
                                    const SimulateOptions& options, const std::string& out_dir);
// The same for a scenario already resolved by ApplyOverrides (its seed, frames and image size
// are not overridden again: the options' overrides are ignored, the rest applies). For a caller
// that needs the resolved scenario itself (skytrack run records and names the run from it).
SimulateSummary SimulateResolvedToDirectory(const scenario::Scenario& resolved,
                                            const SimulateOptions& options,
                                            const std::string& out_dir);

// The seqinfo.ini of a simulated sequence of `frames` frames (img1/, .jpg).
SequenceInfo SequenceInfoOf(const scenario::Scenario& resolved, int frames);

// The JPEG bytes every sequence frame is written as (quality as given, no optimisation), from
// a BGR image; empty when OpenCV cannot encode it.
std::string EncodeJpeg(const cv::Mat& bgr, int quality);

// The sequence directory writer SimulateResolvedToDirectory uses (the layout above), for a
// caller that makes the frames itself (the closed loop, experiment/closed_loop.h): the
// constructor clears an earlier sequence there and makes the folders; Add takes each frame in
// order (its JPEG written on a thread of its own, from `encoded_jpeg` as it is when given, else
// encoded from SimFrame::rgb); Finish writes the text files, seqinfo.ini last.
class SequenceWriter final {
 public:
  SequenceWriter(const scenario::Scenario& resolved, const std::string& out_dir,
                 bool write_images, int jpeg_quality = 90);
  ~SequenceWriter();
  SequenceWriter(const SequenceWriter&) = delete;
  SequenceWriter& operator=(const SequenceWriter&) = delete;
  void Add(const SimFrame& frame, std::string encoded_jpeg = {});
  void Finish();
  size_t gt_rows() const;
  size_t det_rows() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skytrack::sim::pipeline
