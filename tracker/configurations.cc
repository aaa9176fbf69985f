#include "tracker/configurations.h"

#include <chrono>
#include <iostream>
#include <stdexcept>

#include "core/error.h"
#include "tracker/fuser.h"
#include "tracker/geo_ekf.h"
#include "tracker/greedy.h"
#include "tracker/mht/mht.h"
#include "tracker/pixel_ekf.h"
#include "tracker/sequence.h"
#include "tracker/ssd.h"

namespace skytrack::tracker {
namespace {

struct Entry {
  std::string name, description;
  TrackerFactory factory;
};

// Adds to an associator's Stats the comparator's Counters() (the MHT reports only the numerical
// health) and fixed entries (e.g. a documented fallback). `scorer` is owned by `inner`.
class WithExtraStats final : public Associator {
 public:
  WithExtraStats(std::unique_ptr<Associator> inner, const SignatureComparator* scorer,
                 std::map<std::string, double> extra)
      : inner_(std::move(inner)), scorer_(scorer), extra_(std::move(extra)) {}
  std::string name() const override { return inner_->name(); }
  void ProcessFrame(const FrameInput& frame) override { inner_->ProcessFrame(frame); }
  std::vector<TrackBox> Finish() override { return inner_->Finish(); }
  std::map<std::string, double> Stats() const override {
    auto s = inner_->Stats();
    if (scorer_)
      for (const auto& [k, v] : scorer_->Counters()) s.emplace(k, v);
    for (const auto& [k, v] : extra_) s[k] = v;
    return s;
  }

 private:
  std::unique_ptr<Associator> inner_;
  const SignatureComparator* scorer_;
  std::map<std::string, double> extra_;
};

std::unique_ptr<Associator> MakeMht(std::unique_ptr<SignatureComparator> scorer,
                                    std::map<std::string, double> extra = {}) {
  const SignatureComparator* raw = scorer.get();
  return std::make_unique<WithExtraStats>(MakeMhtAssociator(MhtOptions{}, std::move(scorer)), raw,
                                          std::move(extra));
}

std::vector<Entry>& Registry() {
  static std::vector<Entry> registry = [] {
    std::vector<Entry> r;
    r.push_back({"greedy-ekf", "greedy association, pixel EKF (the paper's baseline)",
                 [](const TrackerContext&) {
                   return MakeGreedyAssociator(GreedyOptions{},
                                               std::make_unique<PixelEkfComparator>());
                 }});
    r.push_back({"mht-ekf", "track-oriented MHT, pixel EKF only",
                 [](const TrackerContext&) {
                   return MakeMht(std::make_unique<PixelEkfComparator>());
                 }});
    r.push_back({"mht-ekf-ssd", "track-oriented MHT, 50/50 fusion of pixel EKF and chip SSD",
                 [](const TrackerContext&) {
                   return MakeMht(MakeKinematicVisualFuser(std::make_unique<PixelEkfComparator>(),
                                                           std::make_unique<SsdComparator>()));
                 }});
    r.push_back(
        {"mht-geoekf-ssd",
         "track-oriented MHT, 50/50 fusion of ground-plane EKF (through the metadata camera) and "
         "chip SSD; pixel EKF without metadata",
         [](const TrackerContext& ctx) -> std::unique_ptr<Associator> {
           if (!ctx.has_metadata) {
             std::cerr << "warning: mht-geoekf-ssd: sequence"
                       << (ctx.info.name.empty() ? "" : " " + ctx.info.name)
                       << " has no metadata.csv; using the pixel EKF instead of the geo EKF\n";
             return MakeMht(MakeKinematicVisualFuser(std::make_unique<PixelEkfComparator>(),
                                                     std::make_unique<SsdComparator>()),
                            {{"geoekf_fallback_pixel", 1}});
           }
           std::optional<geometry::Geodetic> anchor;
           if (ctx.first_metadata) {
             anchor = geometry::Geodetic{ctx.first_metadata->frame_center_latitude_deg,
                                         ctx.first_metadata->frame_center_longitude_deg,
                                         ctx.first_metadata->frame_center_elevation_m};
           }
           return MakeMht(MakeKinematicVisualFuser(
               std::make_unique<GeoEkfComparator>(GeoEkfOptions{}, anchor),
               std::make_unique<SsdComparator>()));
         }});
    return r;
  }();
  return registry;
}

const Entry* Find(const std::string& name) {
  for (const Entry& e : Registry())
    if (e.name == name) return &e;
  return nullptr;
}

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace

void RegisterConfiguration(const std::string& name, const std::string& description,
                           TrackerFactory factory) {
  if (name.empty()) throw std::invalid_argument("RegisterConfiguration: empty name");
  if (Find(name)) throw std::invalid_argument("RegisterConfiguration: " + name + " exists");
  if (!factory) throw std::invalid_argument("RegisterConfiguration: null factory");
  Registry().push_back({name, description, std::move(factory)});
}

std::vector<std::string> ListConfigurations() {
  std::vector<std::string> names;
  for (const Entry& e : Registry()) names.push_back(e.name);
  return names;
}

std::string DescribeConfiguration(const std::string& name) {
  const Entry* e = Find(name);
  return e ? e->description : "";
}

std::unique_ptr<Associator> MakeTracker(const std::string& name, const SequenceInfo& info,
                                        bool has_metadata, const FrameMetadata* first_metadata) {
  const Entry* e = Find(name);
  if (!e) {
    std::string valid;
    for (const std::string& n : ListConfigurations()) valid += (valid.empty() ? "" : ", ") + n;
    throw InputError({"", 0, 0}, "--tracker", name,
                     "unknown tracker configuration; valid names: " + valid);
  }
  TrackerContext ctx;
  ctx.info = info;
  ctx.has_metadata = has_metadata;
  ctx.first_metadata = has_metadata ? first_metadata : nullptr;
  return e->factory(ctx);
}

TrackerRun RunTracker(const std::string& name, const std::string& sequence_dir,
                      const std::function<void(int, int)>& progress) {
  using Clock = std::chrono::steady_clock;
  // Check the name before reading the sequence: a typo should not wait for the input.
  if (!Find(name)) MakeTracker(name, SequenceInfo{}, false);
  const SequenceReader reader(sequence_dir);
  TrackerRun run;
  run.configuration = name;
  auto tracker = MakeTracker(name, reader.info(), reader.has_metadata(),
                             reader.has_metadata() ? &reader.metadata().front() : nullptr);
  Clock::duration read{}, track{};
  for (int f = 1; f <= reader.num_frames(); ++f) {
    const auto t0 = Clock::now();
    const FrameInput in = reader.ReadFrame(f);
    const auto t1 = Clock::now();
    tracker->ProcessFrame(in);
    const auto t2 = Clock::now();
    read += t1 - t0;
    track += t2 - t1;
    if (progress) progress(f, reader.num_frames());
  }
  const auto t3 = Clock::now();
  run.tracks = tracker->Finish();
  track += Clock::now() - t3;
  run.stats = tracker->Stats();
  run.stats["frames_unreadable_image"] = reader.frames_unreadable_image();
  run.frames = reader.num_frames();
  run.read_s = Seconds(read);
  run.track_s = Seconds(track);
  return run;
}

}  // namespace skytrack::tracker
