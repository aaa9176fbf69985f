#include "sim/pipeline/simulator.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "detect/detect.h"
#include "geometry/attitude.h"
#include "geometry/geodesy.h"
#include "geometry/misb0601.h"
#include "scenario/load.h"
#include "sim/assets/model.h"
#include "sim/assets/pose.h"
#include "sim/flight/commands.h"
#include "sim/flight/flight.h"
#include "sim/pipeline/detector.h"
#include "sim/pipeline/effects.h"
#include "sim/pipeline/events.h"
#include "sim/pipeline/occlusion.h"
#include "sim/pipeline/random.h"
#include "sim/pipeline/scene.h"

namespace skytrack::sim::pipeline {
namespace fs = std::filesystem;

namespace {

Rng StreamRng(uint64_t seed, uint32_t stream) {
  std::seed_seq seq{uint32_t(seed & 0xffffffffu), uint32_t(seed >> 32), stream};
  return Rng(seq);
}

// {length, width, height} of a model standing at the origin (bounds of every posed mesh).
Eigen::Vector3d ModelSize_m(const assets::Model& model) {
  const auto X_WN = assets::PoseNodes(model, Eigen::Matrix4d::Identity());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (size_t n = 0; n < model.nodes.size(); ++n)
    for (int mi : model.nodes[n].meshes) {
      const auto& m = model.meshes[size_t(mi)];
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector4d p((c & 1) ? m.bounds_max_N_m[0] : m.bounds_min_N_m[0],
                                (c & 2) ? m.bounds_max_N_m[1] : m.bounds_min_N_m[1],
                                (c & 4) ? m.bounds_max_N_m[2] : m.bounds_min_N_m[2], 1.0);
        const Eigen::Vector3d q = (X_WN[n] * p).head<3>();
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
    }
  if (!(hi.x() > lo.x())) return Eigen::Vector3d(4.5, 1.8, 1.5);
  return hi - lo;
}

int ClassOf(scenario::EntityKind k) { return k == scenario::EntityKind::kVehicle ? 3 : 1; }

// Encodes and writes JPEGs on a thread of its own, so encoding one frame overlaps rendering the
// next. At most `depth` frames wait; Push blocks beyond that. Finish() rethrows a write failure.
class JpegWriter final {
 public:

  JpegWriter(int quality, size_t depth) : quality_(quality), depth_(depth), thread_([this] { Run(); }) {}
  ~JpegWriter() {
    try {
      Finish();
    } catch (...) {
    }
  }
  // Encodes `bgr` (or writes `encoded` as it is, when not empty) to `path`.
  void Push(std::string path, cv::Mat bgr, std::string encoded = {}) {
    std::unique_lock<std::mutex> lock(mutex_);
    space_.wait(lock, [&] { return queue_.size() < depth_ || error_; });
    if (error_) std::rethrow_exception(error_);
    queue_.push_back({std::move(path), std::move(bgr), std::move(encoded)});
    ready_.notify_one();
  }
  void Finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
      ready_.notify_one();
    }
    if (thread_.joinable()) thread_.join();
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void Run() {
    for (;;) {
      Job job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [&] { return !queue_.empty() || done_; });
        if (queue_.empty()) return;
        job = std::move(queue_.front());
        queue_.pop_front();
        space_.notify_one();
      }
      // Encoded in memory, then written whole (temporary name + rename): a killed run never
      // leaves a cut JPEG under its final name.
      std::exception_ptr error;
      try {
        if (job.encoded.empty()) job.encoded = EncodeJpeg(job.bgr, quality_);
        if (job.encoded.empty()) throw std::runtime_error("cannot encode JPEG for " + job.path);
        WriteFileAtomically(job.path, job.encoded);
      } catch (...) {
        error = std::current_exception();
      }
      if (error) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = error;
        space_.notify_all();
        return;
      }
    }
  }
  int quality_;
  size_t depth_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  struct Job {
    std::string path;
    cv::Mat bgr;
    std::string encoded;
  };
  std::deque<Job> queue_;
  bool done_ = false;
  std::exception_ptr error_;  // the writer thread's first failure (e.g. InputError naming the file)
  std::thread thread_;
};

}  // namespace

SequenceInfo SequenceInfoOf(const scenario::Scenario& sc, int frames) {
  SequenceInfo info;
  info.name = sc.name;
  info.frame_rate_hz = sc.frame_rate_hz;
  info.length_frames = frames;
  info.image_width_px = sc.image.width_px;
  info.image_height_px = sc.image.height_px;
  info.image_dir = "img1";
  info.image_ext = ".jpg";
  return info;
}

std::string EncodeJpeg(const cv::Mat& bgr, int quality) {
  const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY, quality, cv::IMWRITE_JPEG_OPTIMIZE, 0};
  std::vector<uchar> bytes;
  try {
    if (!cv::imencode(".jpg", bgr, bytes, params)) return {};
  } catch (const cv::Exception&) {
    return {};
  }
  return std::string(bytes.begin(), bytes.end());
}

scenario::Scenario ApplyOverrides(const scenario::Scenario& in, const SimulateOptions& o) {
  scenario::Scenario s = in;
  if (o.seed) s.seed = *o.seed;
  if (o.frames) {
    if (*o.frames < 1)
      throw InputError({"--frames", 0, 0}, "--frames", std::to_string(*o.frames), "must be at least 1");
    s.frame_count = *o.frames;
    // A shorter run keeps the events that start within it, cut at its end.
    std::vector<scenario::EventSpec> kept;
    for (auto ev : s.events)
      if (ev.first_frame <= s.frame_count) {
        ev.last_frame = std::min(ev.last_frame, s.frame_count);
        kept.push_back(ev);
      }
    s.events = kept;
  }
  if (o.width_px) s.image.width_px = *o.width_px;
  if (o.height_px) s.image.height_px = *o.height_px;
  scenario::ValidateScenario(s);
  return s;
}

struct Simulator::Impl {
  scenario::Scenario sc;
  bool colour = true;
  std::unique_ptr<world::WorldModel> world;
  world::WorldState ws;
  assets::MeshLibrary library;
  SceneContent content;
  flight::FlightModel flight_model;  // sim/flight's rig: platform, gimbal, zoom, camera
  flight::FlightState flight_state;
  flight::GroundRayCaster ground;
  std::unique_ptr<render::Renderer> renderer;
  std::unique_ptr<DetectorModel> detector;
  std::unique_ptr<detect::MotionDetector> motion;  // detector.kind motion
  ImageEffects effects;
  std::vector<TruthEntityInfo> truth_info;
  std::vector<double> centre_height_m;  // gimbal follow: aim at the body's middle
  Rng det_rng, jitter_rng, noise_rng;
  int done = 0;

  Impl(const scenario::Scenario& s, bool render_colour, render::RenderBackend backend,
       const Eigen::Vector3d& camera_lever_arm_B)
      : sc(s),
        colour(render_colour || s.detector.kind != scenario::DetectorKind::kEmulated),
        library(""),
        flight_model(s),
        effects(s.events),
        det_rng(StreamRng(s.seed, 1)),
        jitter_rng(StreamRng(s.seed, 2)),
        noise_rng(StreamRng(s.seed, 3)) {
    // Vehicle collision boxes from their meshes (loading also checks the files exist).
    world::WorldOptions wopt;
    for (const auto& e : sc.entities) {
      if (e.kind != scenario::EntityKind::kVehicle) continue;
      const std::string mesh = e.mesh.empty() ? scenario::DefaultMesh(e.kind) : e.mesh;
      const std::string path = scenario::ResolveAssetPath(sc, mesh);
      try {
        wopt.vehicle_size_m[mesh] = ModelSize_m(*library.Get(path));
      } catch (const InputError& err) {
        throw InputError(sc.source_file.empty() ? path : sc.source_file,
                         "entity '" + e.id + "': mesh '" + mesh + "': cannot load " + path + " (" +
                             err.what() + ")");
      }
    }
    world = std::make_unique<world::WorldModel>(sc, wopt);
    ws = world::InitialState(*world);
    content = MakeSceneContent(sc, *world, &library);

    for (size_t i = 0; i < sc.entities.size(); ++i) {
      const auto& e = sc.entities[i];
      truth_info.push_back({e.target, ClassOf(e.kind)});
      centre_height_m.push_back(0.5 * world->entities()[i].body.height_m);
    }
    flight_model.lever_arm_B = camera_lever_arm_B;
    flight_state = flight::InitialFlightState(flight_model, FollowTarget_W());
    // Frame centre: the optical axis against the terrain (not the occluders), by Bullet ray test.
    const world::WorldModel* w = world.get();
    ground = [w](const Eigen::Vector3d& o, const Eigen::Vector3d& d) -> std::optional<Eigen::Vector3d> {
      Eigen::Vector3d hit;
      if (!w->RayCast(o, d, 50000.0, &hit, false)) return std::nullopt;
      return hit;
    };
    renderer = render::MakeRenderer(backend, sc.image.width_px, sc.image.height_px);
    detector = std::make_unique<DetectorModel>(sc);
    if (sc.detector.kind == scenario::DetectorKind::kMotion)
      motion = std::make_unique<detect::MotionDetector>(detect::MotionOptions{}, sc.image.width_px,
                                                        sc.image.height_px);
  }

  // Gimbal follow mode: the followed entity's middle now, or none while it does not exist.
  std::optional<Eigen::Vector3d> FollowTarget_W() const {
    const int i = flight_model.follow_entity_index;
    if (i < 0 || !ws.entities[size_t(i)].active) return std::nullopt;
    return ws.entities[size_t(i)].p_W + Eigen::Vector3d(0, 0, centre_height_m[size_t(i)]);
  }

  // Every entity's state for the event truth: the silhouettes of the active entities that do
  // not show (fully hidden or out of view; an out-of-view one costs no drawing, the renderer
  // skips an entity whose mesh bounds miss the image), and what hides those partly or wholly
  // hidden (occlusion.h).
  void FillEventState(const render::RenderScene& scene, const geometry::PinholeCamera& camera,
                      const std::vector<EntityTruth>& truth, SimFrame* f) const {
    f->entities.assign(sc.entities.size(), EntityFrameState{});
    std::vector<uint32_t> unseen;
    for (size_t i = 0; i < sc.entities.size(); ++i) {
      EntityFrameState& e = f->entities[i];
      e.active = ws.entities[i].active;
      e.east_m = ws.entities[i].p_W.x();
      e.north_m = ws.entities[i].p_W.y();
      e.up_m = ws.entities[i].p_W.z();
      if (e.active) unseen.push_back(uint32_t(i + 1));
    }
    for (const EntityTruth& t : truth) {
      EntityFrameState& e = f->entities[size_t(t.id - 1)];
      e.silhouette_px = t.silhouette_px;
      e.visible_px = t.visible_px;
      e.visibility = t.visibility;
      unseen.erase(std::remove(unseen.begin(), unseen.end(), uint32_t(t.id)), unseen.end());
    }
    if (!unseen.empty())
      for (const auto& px : renderer->RenderSilhouettes(scene, unseen))
        f->entities[px.entity_id - 1].silhouette_px = px.pixel_count;
    for (size_t i = 0; i < f->entities.size(); ++i) {
      EntityFrameState& e = f->entities[i];
      if (e.active && e.visible_px < e.silhouette_px)
        e.occluded_by = FindOcclusionCauses(*world, ws, camera, int(i));
    }
  }

  SimFrame Next(const flight::SensorCommand* command) {
    if (done >= sc.frame_count) throw std::logic_error("Simulator::Next: past the last frame");
    if (command && !flight_model.commanded)
      throw std::logic_error("Simulator::Next: a sensor command needs gimbal mode track");
    const int k = done + 1;
    const double t = flight::FrameTime_s(flight_model, k);
    // Advance the world, then the aircraft and gimbal (aiming at the world's new state), to this
    // frame's time; the camera and metadata row come from sim/flight's View.
    if (k > 1) {
      world::Step(*world, &ws, flight_model.frame_period_s);
      if (flight_model.commanded)
        flight::StepToFrame(flight_model, command ? *command : flight::SensorCommand{},
                            &flight_state, k);
      else
        flight::StepToFrame(flight_model, FollowTarget_W(), &flight_state, k);
    }
    flight::FrameView view = flight::View(flight_model, flight_state, k, &jitter_rng, ground);
    const geometry::PinholeCamera& camera = view.camera;

    // Render colour (optional) and ids; silhouettes of the entities that show.
    const render::RenderScene scene = BuildRenderScene(content, *world, ws, camera);
    render::FrameBuffers fb = renderer->Render(
        scene, colour ? render::Passes::kColourAndIds : render::Passes::kIdsOnly);
    const auto visible_px = render::CountIdPixels(fb.ids, fb.width_px, fb.height_px);
    std::map<uint32_t, PixelRegion> visible, silhouettes;
    std::vector<uint32_t> shown;
    for (const auto& [id, px] : visible_px) {
      if (id == 0 || px.pixel_count <= 0) continue;
      visible[id] = {px.pixel_count, px.box};
      shown.push_back(id);
    }
    if (!shown.empty())
      for (const auto& px : renderer->RenderSilhouettes(scene, shown))
        silhouettes[px.entity_id] = {px.pixel_count, px.box};

    SimFrame f;
    f.frame = k;
    f.t_s = t;
    f.truth = CombineTruth(visible, silhouettes, truth_info);
    FillEventState(scene, camera, f.truth, &f);
    f.sensor.hfov_deg = view.metadata.sensor_hfov_deg;
    f.sensor.gimbal_pan_deg = flight_state.gimbal.angles.azimuth_deg;
    f.sensor.gimbal_tilt_deg = flight_state.gimbal.angles.elevation_deg;
    f.sensor.gimbal_roll_deg = flight_state.gimbal.angles.roll_deg;
    f.sensor.platform_heading_deg = flight_state.platform.heading_deg;
    f.gt = GroundTruthRows(k, f.truth);
    f.detections = detector->Detect(k, f.truth, sc.image.width_px, sc.image.height_px, det_rng,
                                    &f.detection_entities);
    f.metadata = view.metadata;
    if (colour) {
      f.rgb = cv::Mat(fb.height_px, fb.width_px, CV_8UC3, fb.rgb.data()).clone();
      effects.Apply(k, &f.rgb, noise_rng);
    }
    if (sc.detector.kind != scenario::DetectorKind::kEmulated) {
      // A detector that reads the rendered frame (after the image effects, before JPEG) replaces
      // the emulated one; each detection is linked to the gt box it overlaps most (IoU >= 0.3).
      cv::Mat bgr;
      cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
      f.detections = motion ? motion->Detect(k, bgr, &f.metadata) : detect::DetectHog(k, bgr, {});
      f.detection_entities.assign(f.detections.size(), 0);
      for (size_t i = 0; i < f.detections.size(); ++i) {
        double best = 0.3;
        for (const GroundTruthBox& g : f.gt) {
          const double o = IoU(f.detections[i].box, g.box);
          if (o >= best) best = o, f.detection_entities[i] = g.id;
        }
      }
    }
    f.ids = std::move(fb.ids);
    ++done;
    return f;
  }
};

Simulator::Simulator(const scenario::Scenario& scenario, bool render_colour,
                     render::RenderBackend backend, const Eigen::Vector3d& camera_lever_arm_B)
    : impl_(std::make_unique<Impl>(scenario, render_colour, backend, camera_lever_arm_B)) {}
Simulator::~Simulator() = default;
int Simulator::frame_count() const { return impl_->sc.frame_count; }
int Simulator::frames_done() const { return impl_->done; }
SimFrame Simulator::Next() { return impl_->Next(nullptr); }
SimFrame Simulator::Next(const flight::SensorCommand& command) { return impl_->Next(&command); }
const scenario::Scenario& Simulator::scenario() const { return impl_->sc; }
const world::WorldModel& Simulator::world() const { return *impl_->world; }
const world::WorldState& Simulator::world_state() const { return impl_->ws; }
const render::Renderer& Simulator::renderer() const { return *impl_->renderer; }

SimulateSummary SimulateToDirectory(const scenario::Scenario& scenario,
                                    const SimulateOptions& options, const std::string& out_dir) {
  return SimulateResolvedToDirectory(ApplyOverrides(scenario, options), options, out_dir);
}

struct SequenceWriter::Impl {
  scenario::Scenario sc;
  fs::path out, img;
  bool write_images = true;
  int jpeg_quality = 90;
  std::vector<GroundTruthBox> gt;
  std::vector<Detection> det;
  std::vector<FrameMetadata> md;
  std::unique_ptr<JpegWriter> writer;
  EventFinder events;
  int frames = 0;
  Impl(const scenario::Scenario& s, const std::string& out_dir, bool images, int quality)
      : sc(s), out(out_dir), img(fs::path(out_dir) / "img1"), write_images(images),
        jpeg_quality(quality), events(s) {}
};

SequenceWriter::SequenceWriter(const scenario::Scenario& sc, const std::string& out_dir,
                               bool write_images, int jpeg_quality)
    : impl_(std::make_unique<Impl>(sc, out_dir, write_images, jpeg_quality)) {
  const fs::path& out = impl_->out;
  const fs::path& img = impl_->img;
  // Output folders. A path that should be a folder but is a file is bad input, named.
  std::error_code ec;
  for (const fs::path& dir : {out, out / "gt", out / "det", img})
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
      throw InputError(dir.string(), "exists and is not a folder (the sequence directory needs "
                                     "it as a folder)");
  // The earlier sequence goes first, seqinfo.ini before everything else: a directory without
  // seqinfo.ini is an incomplete sequence (docs/outputs.md), so an interrupted or failed
  // run never leaves new files beside old ones that look like one sequence.
  for (const fs::path& p : {out / "seqinfo.ini", out / "gt" / "gt.txt", out / "det" / "det.txt",
                            out / "metadata.csv", out / "metadata.klv", out / "events.csv",
                            out / "scenario.resolved.yaml"})
    RemoveFileIfPresent(p.string());
  if (fs::is_directory(img, ec))
    for (const auto& entry : fs::directory_iterator(img)) {
      const std::string name = entry.path().filename().string();
      if (name.size() == 10 && name.substr(6) == ".jpg") RemoveFileIfPresent(entry.path().string());
    }
  fs::create_directories(out / "gt", ec);
  fs::create_directories(out / "det", ec);
  if (write_images) fs::create_directories(img, ec);
  for (const fs::path& dir : {out / "gt", out / "det"})
    if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "cannot create folder");
  if (write_images && !fs::is_directory(img, ec))
    throw InputError(img.string(), "cannot create folder");
  if (write_images) impl_->writer = std::make_unique<JpegWriter>(jpeg_quality, 3);
}

SequenceWriter::~SequenceWriter() = default;

void SequenceWriter::Add(const SimFrame& f, std::string encoded_jpeg) {
  Impl& w = *impl_;
  ++w.frames;
  w.events.Add(f);
  w.gt.insert(w.gt.end(), f.gt.begin(), f.gt.end());
  w.det.insert(w.det.end(), f.detections.begin(), f.detections.end());
  w.md.push_back(f.metadata);
  if (w.write_images) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.jpg", f.frame);
    cv::Mat bgr;
    if (encoded_jpeg.empty()) cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
    w.writer->Push((w.img / name).string(), std::move(bgr), std::move(encoded_jpeg));
  }
}

void SequenceWriter::Finish() {
  Impl& w = *impl_;
  if (w.writer) w.writer->Finish();
  const fs::path& out = w.out;
  const SequenceInfo info = SequenceInfoOf(w.sc, w.frames);
  // Each file whole or not at all (temporary name + rename); seqinfo.ini last, as the marker
  // that the directory holds one complete sequence.
  WriteGroundTruth((out / "gt" / "gt.txt").string(), w.gt);
  WriteDetections((out / "det" / "det.txt").string(), w.det);
  WriteMetadata((out / "metadata.csv").string(), w.md);
  // The same rows as MISB ST 0601 KLV packets, one per frame in order (geometry/misb0601.h);
  // the CSV stays the lossless source.
  std::string klv;
  for (const FrameMetadata& m : w.md) klv += geometry::misb0601::EncodePacket(m);
  WriteFileAtomically((out / "metadata.klv").string(), klv);
  WriteEvents((out / "events.csv").string(), w.events.Finish());
  WriteFileAtomically((out / "scenario.resolved.yaml").string(), scenario::EmitScenario(w.sc));
  WriteSequenceInfo((out / "seqinfo.ini").string(), info);
}

size_t SequenceWriter::gt_rows() const { return impl_->gt.size(); }
size_t SequenceWriter::det_rows() const { return impl_->det.size(); }

SimulateSummary SimulateResolvedToDirectory(const scenario::Scenario& sc,
                                            const SimulateOptions& options,
                                            const std::string& out_dir) {
  if (!options.commands.empty() && sc.gimbal.mode != scenario::GimbalMode::kTrack)
    throw InputError({"--commands", 0, 0}, "gimbal.mode", scenario::ToString(sc.gimbal.mode),
                     "replaying commands needs a scenario in gimbal mode track");
  Simulator sim(sc, options.write_images || options.render_colour, options.backend);
  SequenceWriter writer(sc, out_dir, options.write_images, options.jpeg_quality);
  for (int k = 1; k <= sc.frame_count; ++k) {
    // The command issued after frame k - kCommandLatencyFrames (sim/flight/commands.h).
    const int issued_after = k - flight::kCommandLatencyFrames;
    SimFrame f = issued_after >= 1 && size_t(issued_after) <= options.commands.size()
                     ? sim.Next(options.commands[size_t(issued_after - 1)])
                     : sim.Next();
    if (options.on_frame) options.on_frame(f);
    writer.Add(f);
    if (options.progress) options.progress(k, sc.frame_count);
  }
  writer.Finish();

  SimulateSummary s;
  s.frames = sc.frame_count;
  s.gt_rows = writer.gt_rows();
  s.det_rows = writer.det_rows();
  s.renderer = sim.renderer().description();
  return s;
}

}  // namespace skytrack::sim::pipeline
