#include "experiment/closed_loop.h"

#include <chrono>
#include <malloc.h>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <deque>
#include <fstream>
#include <condition_variable>
#include <functional>
#include <future>
#include <thread>
#include <mutex>
#include <filesystem>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "control/controller.h"
#include "core/error.h"
#include "core/file_io.h"
#include "geometry/metadata.h"
#include "sim/flight/commands.h"
#include "sim/pipeline/simulator.h"
#include "tracker/sequence.h"
#include "tracker/track_class.h"

namespace skytrack::experiment {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

int EntityIndex(const scenario::Scenario& sc, const std::string& id) {
  for (size_t i = 0; i < sc.entities.size(); ++i)
    if (sc.entities[i].id == id) return int(i);
  return -1;
}

// The metrics, frame by frame.
class MetricsAccumulator {
 public:
  MetricsAccumulator(int entity_index, double centre_height_m, int width_px, int height_px,
                     geometry::LocalFrame frame)
      : entity_(entity_index), centre_height_m_(centre_height_m), width_(width_px),
        height_(height_px), frame_(std::move(frame)) {}

  void Add(const sim::pipeline::SimFrame& f, const control::TrackController& controller,
           const std::vector<TrackBox>& tracks, bool designated) {
    if (!designated) return;
    if (m_.designated_frame == 0) m_.designated_frame = f.frame;
    const auto& e = f.entities[size_t(entity_)];
    if (!e.active) return;
    ++m_.frames_judged;
    // In the image: the entity's middle projects inside it through the frame's camera (hidden
    // or not, and however few pixels it covers in a wide view).
    bool in_image = false;
    {
      const geometry::PinholeCamera cam =
          geometry::CameraFromMetadata(f.metadata, frame_, width_, height_);
      Eigen::Vector2d uv;
      in_image = cam.Project(Eigen::Vector3d(e.east_m, e.north_m, e.up_m + centre_height_m_), &uv) &&
                 uv.x() >= 0 && uv.x() < width_ && uv.y() >= 0 && uv.y() < height_;
    }
    const sim::pipeline::EntityTruth* truth = nullptr;
    for (const auto& t : f.truth)
      if (t.id == entity_ + 1) truth = &t;
    const bool locked = controller.state() == control::LoopState::kLocked;
    if (in_image) ++on_target_;
    if (truth) {
      const double dx = truth->full_box.cx_px() - 0.5 * width_, dy = truth->full_box.cy_px() - 0.5 * height_;
      centre_sum_ += std::hypot(dx, dy);
      height_sum_ += truth->full_box.h_px;
      ++shown_;
      if (locked)
        for (const TrackBox& t : tracks)
          if (t.id == controller.track_id() && IoU(t.box, truth->full_box) >= 0.3) ++track_on_;
    }
    // Losses and re-locks.
    if (was_in_image_ && !in_image) {
      ++m_.lock_losses;
      lost_since_s_ = f.t_s;
    }
    if (lost_since_s_ && in_image && locked) {
      relock_sum_ += f.t_s - *lost_since_s_;
      ++relocks_;
      lost_since_s_.reset();
    }
    was_in_image_ = in_image;
  }

  ClosedLoopMetrics Finish(const control::TrackController& controller) {
    if (m_.frames_judged > 0) {
      m_.time_on_target = double(on_target_) / m_.frames_judged;
      m_.track_on_target = double(track_on_) / m_.frames_judged;
    }
    if (shown_ > 0) {
      m_.centring_error_px = centre_sum_ / shown_;
      m_.centring_error_pct = 100.0 * m_.centring_error_px / width_;
      m_.target_height_px = height_sum_ / shown_;
    }
    if (relocks_ > 0) m_.relock_time_s = relock_sum_ / relocks_;
    m_.relocks_missing = m_.lock_losses - relocks_;
    m_.controller = controller.Counters();
    return m_;
  }

 private:
  int entity_;
  double centre_height_m_;
  int width_, height_;
  geometry::LocalFrame frame_;
  ClosedLoopMetrics m_;
  long on_target_ = 0, track_on_ = 0, shown_ = 0, relocks_ = 0;
  double centre_sum_ = 0, height_sum_ = 0, relock_sum_ = 0;
  bool was_in_image_ = true;
  std::optional<double> lost_since_s_;
};

// One thread that runs the jobs it is given, one at a time, in order; each job's future says
// when it is done (and carries its exception).
class FrameWorker {
 public:
  using Done = std::future<void>;
  FrameWorker() : thread_([this] { Loop(); }) {}
  ~FrameWorker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    ready_.notify_one();
    thread_.join();
  }
  Done Run(std::function<void()> job) {
    std::packaged_task<void()> task(std::move(job));
    Done done = task.get_future();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      jobs_.push_back(std::move(task));
    }
    ready_.notify_one();
    return done;
  }

 private:
  void Loop() {
    for (;;) {
      std::packaged_task<void()> task;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
        if (jobs_.empty()) return;
        task = std::move(jobs_.front());
        jobs_.pop_front();
      }
      task();
    }
  }
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::packaged_task<void()>> jobs_;
  bool stop_ = false;
  std::thread thread_;
};

control::ControllerSetup ControllerSetupFor(const scenario::Scenario& sc) {
  control::ControllerSetup cs;
  cs.spec = sc.gimbal.track;
  cs.servo_lag_s = sc.gimbal.follow_lag_s;
  cs.frame_period_s = 1.0 / sc.frame_rate_hz;
  cs.command_latency_frames = sim::flight::kCommandLatencyFrames;
  cs.width_px = sc.image.width_px;
  cs.height_px = sc.image.height_px;
  cs.frame = geometry::LocalFrame(sc.origin.latitude_deg, sc.origin.longitude_deg, sc.origin.altitude_m);
  return cs;
}

void WriteDesignation(const std::string& path, const Designation& d) {
  nlohmann::json j;
  j["frame"] = d.frame;
  j["box"] = {d.box.x_px, d.box.y_px, d.box.w_px, d.box.h_px};
  j["class_id"] = d.class_id;
  WriteFileAtomically(path, j.dump(2) + "\n");
}

}  // namespace

Designation ReadDesignation(const std::string& path) {
  CheckReadableFile(path);
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  const auto bad = [&](const std::string& key, const std::string& rule) {
    throw InputError({path, 0, 0}, key, j.is_object() && j.contains(key) ? j[key].dump() : "", rule);
  };
  if (!j.is_object()) bad("(top level)", "must be a JSON object {frame, box, class_id}");
  Designation d;
  if (!j.contains("frame") || !j["frame"].is_number_integer() || j["frame"].get<long>() < 0)
    bad("frame", "must be an integer >= 0");
  d.frame = j["frame"].get<int>();
  if (!j.contains("box") || !j["box"].is_array() || j["box"].size() != 4)
    bad("box", "must be a list of 4 numbers [x, y, w, h]");
  for (const auto& v : j["box"])
    if (!v.is_number()) bad("box", "must be a list of 4 numbers [x, y, w, h]");
  d.box = {j["box"][0].get<double>(), j["box"][1].get<double>(), j["box"][2].get<double>(),
           j["box"][3].get<double>()};
  if (!j.contains("class_id") || !j["class_id"].is_number_integer()) bad("class_id", "must be an integer");
  d.class_id = j["class_id"].get<int>();
  return d;
}

std::vector<sim::flight::CommandRow> SteerFromSequence(const std::string& sequence_dir,
                                                       const std::string& configuration,
                                                       const tracker::TrackerSetup& setup,
                                                       const scenario::Scenario& sc,
                                                       const Designation& designation) {
  const tracker::ResolvedTracker resolved = tracker::ResolveTracker(configuration, setup);
  const tracker::SequenceReader reader(sequence_dir);
  tracker::TrackerContext ctx;
  ctx.info = reader.info();
  ctx.first_metadata = reader.first_metadata();
  ctx.has_metadata = ctx.first_metadata != nullptr;
  auto tracker = tracker::BuildTracker(resolved, ctx);
  control::TrackController controller(ControllerSetupFor(sc));
  std::vector<sim::flight::CommandRow> rows;
  for (int k = 1; k <= reader.num_frames(); ++k) {
    const tracker::FrameInput in = reader.ReadFrame(k);
    tracker->ProcessFrame(in);
    if (designation.frame == k) controller.Designate(designation.box, designation.class_id);
    rows.push_back(controller.Step(k, in.context.t_s, in.context.metadata, tracker->ConfirmedTracks()));
  }
  return rows;
}

nlohmann::json ClosedLoopToJson(const ClosedLoopMetrics& m) {
  nlohmann::json j;
  j["designated_frame"] = m.designated_frame;
  j["frames_judged"] = m.frames_judged;
  j["time_on_target"] = m.time_on_target;
  j["track_on_target"] = m.track_on_target;
  j["centring_error_px"] = m.centring_error_px;
  j["centring_error_pct"] = m.centring_error_pct;
  j["lock_losses"] = m.lock_losses;
  j["relock_time_s"] = m.relock_time_s ? nlohmann::json(*m.relock_time_s) : nlohmann::json();
  j["relocks_missing"] = m.relocks_missing;
  j["target_height_px"] = m.target_height_px;
  nlohmann::json c = nlohmann::json::object();
  for (const auto& [k, v] : m.controller) c[k] = v;
  j["controller"] = c;
  return j;
}

ClosedLoopRun RunClosedLoop(const scenario::Scenario& sc, const std::string& configuration,
                            const tracker::TrackerSetup& setup, const std::string& dir,
                            const std::function<void(int, int)>& progress) {
  if (sc.gimbal.mode != scenario::GimbalMode::kTrack)
    throw InputError({sc.source_file, 0, 0}, "gimbal.mode", scenario::ToString(sc.gimbal.mode),
                     "the closed loop needs gimbal mode track");
  // Frame-sized buffers (the colour image, the id buffer, the decoded frame: about 1 MB each at
  // 640 x 360) are made on the renderer's thread and freed on the worker's; glibc then maps and
  // unmaps them afresh every frame, and the page faults cost about 30 % of a closed-loop frame
  // (bench/experiment). Keeping them on the heap: a process-wide allocator setting, made once.
  static const bool heap_buffers = [] {
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    return true;
  }();
  (void)heap_buffers;
  const bool oracle = configuration == kOracle;
  std::optional<tracker::ResolvedTracker> resolved;
  if (!oracle) resolved = tracker::ResolveTracker(configuration, setup);  // bad names first
  const int entity = EntityIndex(sc, sc.gimbal.designate);
  if (entity < 0)
    throw InputError({sc.source_file, 0, 0}, "gimbal.designate", sc.gimbal.designate, "no entity has this id");

  ClosedLoopRun run;
  run.configuration = configuration;
  const fs::path out(dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out, ec)) throw InputError(dir, "cannot create folder");
  run.sequence_dir = (out / "sequence").string();
  run.commands_file = (out / "commands.csv").string();
  RemoveFileIfPresent(run.commands_file);

  // The oracle renders no colour (it has no tracker to feed), hence no images.
  const bool images = !oracle;
  const int quality = 90;
  sim::pipeline::Simulator sim(sc, images);
  sim::pipeline::SequenceWriter writer(sc, run.sequence_dir, images, quality);

  const control::ControllerSetup cs = ControllerSetupFor(sc);
  control::TrackController controller(cs);
  const double centre_height_m =
      sc.entities[size_t(entity)].kind == scenario::EntityKind::kVehicle ? 0.75 : 0.9;
  MetricsAccumulator metrics(entity, centre_height_m, sc.image.width_px, sc.image.height_px, cs.frame);

  const SequenceInfo info = sim::pipeline::SequenceInfoOf(sc, sc.frame_count);

  std::deque<FrameMetadata> metadata;  // stable addresses: the tracker may keep pointers
  std::unique_ptr<tracker::Associator> tracker;
  std::vector<sim::flight::CommandRow> commands;
  std::mutex commands_mutex;
  cv::Mat bgr_buffer, decoded_buffer;
  bool designated = false;
  // What the aircraft does with frame k once it is rendered: encode it, decode it for the
  // tracker (exactly the pixels of the file), track, steer, record. Runs on a thread of its
  // own while frame k + 1 renders (the command latency, sim/flight/commands.h).
  const auto process = [&](sim::pipeline::SimFrame f) {
    const int k = f.frame;
    const auto t1 = Clock::now();
    std::string jpeg;
    cv::Mat image;
    if (images) {
      // The frame buffers are reused from frame to frame (a fresh 1 MB buffer a frame costs its
      // page faults every time).
      cv::cvtColor(f.rgb, bgr_buffer, cv::COLOR_RGB2BGR);
      jpeg = sim::pipeline::EncodeJpeg(bgr_buffer, quality);
      if (jpeg.empty()) throw std::runtime_error("cannot encode JPEG of frame " + std::to_string(k));
      if (!f.detections.empty()) {
        const cv::Mat bytes(1, int(jpeg.size()), CV_8U, jpeg.data());
        cv::imdecode(bytes, cv::IMREAD_COLOR, &decoded_buffer);
        image = decoded_buffer;
      }
    }
    const auto t2 = Clock::now();
    metadata.push_back(f.metadata);

    // The operator's designation: the entity's first detection.
    if (!designated)
      for (size_t i = 0; i < f.detections.size(); ++i)
        if (f.detection_entities[i] == entity + 1) {
          controller.Designate(f.detections[i].box, f.detections[i].class_id);
          run.designation = {k, f.detections[i].box, f.detections[i].class_id};
          designated = true;
          break;
        }

    std::vector<TrackBox> tracks;
    if (oracle) {
      for (const auto& t : f.truth)
        if (t.id == entity + 1 && t.visible_px > 0 && designated)
          tracks.push_back({k, 1, t.full_box, 1.0, t.class_id});
    } else {
      if (!tracker) {
        tracker::TrackerContext ctx;
        ctx.info = info;
        ctx.has_metadata = true;
        ctx.first_metadata = &metadata.front();
        tracker = tracker::BuildTracker(*resolved, ctx);
      }
      tracker::FrameInput in;
      in.context.frame = k;
      in.context.t_s = (k - 1) / info.frame_rate_hz;
      in.context.dt_s = k > 1 ? 1.0 / info.frame_rate_hz : 0.0;
      in.context.image_width_px = info.image_width_px;
      in.context.image_height_px = info.image_height_px;
      in.context.metadata = &metadata.back();
      tracker::AddObservations(f.detections, image, &in);
      tracker->ProcessFrame(in);
      tracks = tracker->ConfirmedTracks();
    }
    const auto t3 = Clock::now();
    sim::flight::CommandRow row = controller.Step(k, (k - 1) / info.frame_rate_hz, &metadata.back(), tracks);
    const auto t4 = Clock::now();
    metrics.Add(f, controller, tracks, designated);
    writer.Add(f, std::move(jpeg));
    {
      std::lock_guard<std::mutex> lock(commands_mutex);
      commands.push_back(std::move(row));
    }
    run.encode_s += Seconds(t2 - t1);
    run.track_s += Seconds(t3 - t2);
    run.control_s += Seconds(t4 - t3);
  };

  // Frame k renders with the command issued after frame k - kCommandLatencyFrames (none before),
  // while frame k - 1 is processed: the processing of frame k - 2 is done by then. One worker
  // thread for the whole run (its heap arena, and so its buffers, are reused).
  FrameWorker worker;
  FrameWorker::Done busy;
  for (int k = 1; k <= sc.frame_count; ++k) {
    sim::flight::SensorCommand command;
    bool has_command = false;
    const int issued_after = k - sim::flight::kCommandLatencyFrames;
    if (issued_after >= 1) {
      std::lock_guard<std::mutex> lock(commands_mutex);
      command = commands[size_t(issued_after - 1)].command;
      has_command = true;
    }
    const auto t0 = Clock::now();
    sim::pipeline::SimFrame f = has_command ? sim.Next(command) : sim.Next();
    run.simulate_s += Seconds(Clock::now() - t0);
    if (busy.valid()) busy.get();  // frame k - 1 processed (rethrows its failure)
    auto frame = std::make_shared<sim::pipeline::SimFrame>(std::move(f));
    busy = worker.Run([&process, frame] { process(std::move(*frame)); });
    if (progress) progress(k, sc.frame_count);
  }
  if (busy.valid()) busy.get();
  writer.Finish();
  sim::flight::WriteCommands(run.commands_file, commands);
  WriteDesignation((out / "designation.json").string(), run.designation);
  if (tracker) {
    const auto t0 = Clock::now();
    run.tracks = tracker->Finish();
    tracker::LabelTrackClasses(&run.tracks);
    run.track_s += Seconds(Clock::now() - t0);
    run.stats = tracker->Stats();
  }
  run.frames = sc.frame_count;
  run.metrics = metrics.Finish(controller);
  return run;
}

}  // namespace skytrack::experiment
