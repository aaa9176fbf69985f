#include "tracker/run.h"

#include <chrono>

#include "tracker/counters.h"
#include "tracker/sequence.h"
#include "tracker/track_class.h"

namespace skytrack::tracker {
namespace {

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace

TrackerRun RunTracker(const std::string& name, const std::string& sequence_dir,
                      const std::function<void(int, int)>& progress, const TrackerSetup& setup) {
  using Clock = std::chrono::steady_clock;
  // Check the name and the options before reading the sequence: a typo should not wait for the
  // input.
  const ResolvedTracker resolved = ResolveTracker(name, setup);
  const SequenceReader reader(sequence_dir);
  TrackerRun run;
  run.configuration = name;
  TrackerContext ctx;
  ctx.info = reader.info();
  ctx.first_metadata = reader.first_metadata();
  ctx.has_metadata = ctx.first_metadata != nullptr;
  auto tracker = BuildTracker(resolved, ctx);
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
  LabelTrackClasses(&run.tracks);
  track += Clock::now() - t3;
  run.stats = tracker->Stats();
  MergeCounters({{"frames_unreadable_image", static_cast<double>(reader.frames_unreadable_image())}},
                &run.stats);
  run.frames = reader.num_frames();
  run.read_s = Seconds(read);
  run.track_s = Seconds(track);
  return run;
}

}  // namespace skytrack::tracker
