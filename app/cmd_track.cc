// skytrack track SEQ --tracker NAME [--set PART.KEY=VALUE]... [--models DIR] [--out FILE]: one
// tracker configuration on one sequence.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include "app/commands.h"
#include "app/tracker_setup.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "tracker/configurations.h"

namespace skytrack::app {
namespace {

struct TrackArgs {
  std::string sequence;
  std::string tracker;
  std::string out;
  TrackerSetupArgs setup;
};

void RunTrackCommand(const TrackArgs& args) {
  namespace fs = std::filesystem;
  std::function<void(int, int)> progress;
  if (ProgressWanted()) {
    progress = [](int f, int n) {
      if (f == n || f % 10 == 0) std::fprintf(stderr, "\rtrack: frame %d/%d", f, n);
      if (f == n) std::fprintf(stderr, "\n");
    };
  }
  const tracker::TrackerRun run =
      tracker::RunTracker(args.tracker, args.sequence, progress, ToTrackerSetup(args.setup));

  // Output: stdout for "-", else the file (default SEQ/tracks/NAME.txt; folders created).
  std::string out = args.out;
  if (out.empty()) out = (fs::path(args.sequence) / "tracks" / (args.tracker + ".txt")).string();
  if (out == "-") {
    WriteTracks(std::cout, run.tracks);
    CheckStreamWritten(std::cout, "stdout");
  } else {
    const fs::path parent = fs::path(out).parent_path();
    std::error_code ec;
    if (!parent.empty()) fs::create_directories(parent, ec);
    if (ec) throw InputError(out, "cannot create folder " + parent.string() + ": " + ec.message());
    WriteTracks(out, run.tracks);  // whole or not at all; a failed write throws naming `out`
  }

  // Counters and timing on stderr (timing never goes into the tracks file).
  std::set<int> ids;
  for (const TrackBox& t : run.tracks) ids.insert(t.id);
  std::ostringstream msg;
  msg << "track: " << args.tracker << " on " << args.sequence << ": " << run.frames
      << " frames, " << ids.size() << " tracks, " << run.tracks.size() << " rows -> "
      << (out == "-" ? std::string("stdout") : out) << '\n';
  char buf[160];
  std::snprintf(buf, sizeof buf, "track: %.1f frames/s tracking, %.1f frames/s with input\n",
                run.tracking_fps(), run.total_fps());
  msg << buf;
  for (const auto& [k, v] : run.stats) msg << "  " << k << ": " << FormatNumber(v) << '\n';
  std::cerr << msg.str();
}

}  // namespace

void AddTrackCommand(CLI::App& app) {
  auto args = std::make_shared<TrackArgs>();
  std::string names;
  for (const std::string& n : tracker::ListConfigurations())
    names += "\n  " + n + ": " + tracker::DescribeConfiguration(n);
  CLI::App* cmd = app.add_subcommand(
      "track",
      "Run one tracker configuration on a MOTChallenge sequence directory (seqinfo.ini, "
      "det/det.txt, optional img1/ and metadata.csv) and write MOTChallenge tracker rows "
      "(frame,id,x,y,w,h,conf,class,-1,-1; class: the track's majority detection class). Counters and "
      "speed go to stderr.");
  cmd->add_option("SEQ", args->sequence, "sequence directory")->required();
  cmd->add_option("--tracker", args->tracker, "tracker configuration:" + names)->required();
  cmd->add_option("--out", args->out,
                  "output file (default SEQ/tracks/NAME.txt, folders created; '-' for stdout)");
  AddTrackerSetupOptions(cmd, &args->setup, "each must be an option of the configuration's parts");
  cmd->callback([args] { RunTrackCommand(*args); });
}

}  // namespace skytrack::app
