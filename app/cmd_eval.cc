// skytrack eval: HOTA, CLEAR MOT, identity metrics and EAO of tracker output against ground truth,
// per class, and the per-event scorecard with --events.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/commands.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "eval/classes.h"
#include "eval/evaluate.h"
#include "eval/scorecard.h"

namespace skytrack::app {
namespace {

namespace fs = std::filesystem;

struct EvalOptions {
  std::string gt, tracks, gt_dir, tracks_dir, json, events;
  eval::ScorecardOptions scorecard;
};

// One sequence's scores: class-agnostic (TrackEval-exact), per class, and the scorecard when
// events were given.
struct SequenceScores {
  eval::SequenceMetrics metrics;
  eval::PerClassMetrics per_class;
  std::optional<eval::Scorecard> scorecard;
};

// A sequence's name from its gt path: SEQ for SEQ/gt/gt.txt or SEQ/gt.txt, else the file's stem.
std::string SequenceName(const std::string& gt_path) {
  const fs::path p = fs::absolute(fs::path(gt_path)).lexically_normal();
  if (p.filename() != "gt.txt") return p.stem().string();
  fs::path dir = p.parent_path();
  if (dir.filename() == "gt") dir = dir.parent_path();
  return dir.filename().empty() ? p.stem().string() : dir.filename().string();
}

// `events_path` empty: no scorecard.
SequenceScores EvaluateFiles(const std::string& name, const std::string& gt_path,
                             const std::string& tracks_path, const std::string& events_path = "",
                             const eval::ScorecardOptions& scorecard = {}) {
  eval::SequenceInput in;
  in.name = name;
  in.gt_source = gt_path;
  in.tracks_source = tracks_path;
  in.gt = ReadGroundTruth(gt_path);
  in.tracks = ReadTracks(tracks_path);
  SequenceScores s;
  s.metrics = eval::EvaluateSequence(in);
  s.per_class = eval::EvaluateClasses(in);
  if (!events_path.empty()) s.scorecard = eval::ComputeScorecard(in, ReadEvents(events_path), scorecard);
  return s;
}

// The class-agnostic row, then one row per class.
void AddRows(const eval::SequenceMetrics& m, const eval::PerClassMetrics& per_class,
             std::vector<const eval::SequenceMetrics*>* rows) {
  rows->push_back(&m);
  for (const auto& c : per_class.classes) rows->push_back(&c.metrics);
}

void PrintClassNote(std::ostream& out, const std::vector<const eval::PerClassMetrics*>& parts) {
  for (const auto* p : parts) {
    if (!p->tracks_have_classes) {
      out << "\nper class: not scored: the tracker rows carry no class (column 8, docs/metrics.md "
             "\"Per-class scores\")\n";
      return;
    }
  }
}

// gt-dir/SEQ/gt/gt.txt for every SEQ (sorted by name), paired with tracks-dir/SEQ.txt.
std::vector<SequenceScores> EvaluateDirectories(const std::string& gt_dir,
                                                       const std::string& tracks_dir) {
  if (!fs::is_directory(gt_dir)) throw InputError(gt_dir, "--gt-dir: not a directory");
  if (!fs::is_directory(tracks_dir)) throw InputError(tracks_dir, "--tracks-dir: not a directory");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(gt_dir))
    if (e.is_directory() && fs::is_regular_file(e.path() / "gt" / "gt.txt"))
      names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  if (names.empty())
    throw InputError(gt_dir, "--gt-dir: no sequences found (expected SEQ/gt/gt.txt in sub-directories)");
  std::vector<SequenceScores> out;
  for (const std::string& seq : names) {
    const std::string gt_path = (fs::path(gt_dir) / seq / "gt" / "gt.txt").string();
    const std::string tr_path = (fs::path(tracks_dir) / (seq + ".txt")).string();
    if (!fs::is_regular_file(tr_path))
      throw InputError(tr_path, "no tracker file for sequence " + seq +
                                    " (--tracks-dir must hold SEQ.txt for every SEQ of --gt-dir)");
    out.push_back(EvaluateFiles(seq, gt_path, tr_path));
  }
  return out;
}

void WriteJson(const std::string& path, const nlohmann::json& j) {
  WriteFileAtomically(path, j.dump(2) + "\n");
}

void RunEval(const EvalOptions& o) {
  const bool single = !o.gt.empty() || !o.tracks.empty();
  const bool multi = !o.gt_dir.empty() || !o.tracks_dir.empty();
  if (single == multi || (single && (o.gt.empty() || o.tracks.empty())) ||
      (multi && (o.gt_dir.empty() || o.tracks_dir.empty())))
    throw InputError("skytrack eval", "give either --gt and --tracks, or --gt-dir and --tracks-dir");
  if (multi && !o.events.empty())
    throw InputError("skytrack eval", "--events scores one sequence: give it with --gt and --tracks");
  if (single) {
    const SequenceScores s = EvaluateFiles(SequenceName(o.gt), o.gt, o.tracks, o.events, o.scorecard);
    std::vector<const eval::SequenceMetrics*> rows;
    AddRows(s.metrics, s.per_class, &rows);
    eval::PrintTable(std::cout, rows);
    PrintClassNote(std::cout, {&s.per_class});
    if (s.scorecard) {
      std::cout << '\n';
      eval::PrintScorecard(std::cout, *s.scorecard);
    }
    if (!o.json.empty()) {
      nlohmann::json j = eval::MetricsToJson(s.metrics);
      j["sequence"] = s.metrics.name;
      j["per_class"] = eval::PerClassToJson(s.per_class);
      if (s.scorecard) j["scorecard"] = eval::ScorecardToJson(*s.scorecard);
      WriteJson(o.json, j);
    }
    return;
  }
  const std::vector<SequenceScores> seqs = EvaluateDirectories(o.gt_dir, o.tracks_dir);
  std::vector<eval::SequenceMetrics> metrics;
  std::vector<const eval::PerClassMetrics*> per_class;
  for (const auto& s : seqs) {
    metrics.push_back(s.metrics);
    per_class.push_back(&s.per_class);
  }
  const eval::SequenceMetrics overall = eval::CombineSequences(metrics);
  const eval::PerClassMetrics overall_classes = eval::CombineClasses(per_class);
  std::vector<const eval::SequenceMetrics*> rows;
  for (const auto& s : seqs) AddRows(s.metrics, s.per_class, &rows);
  AddRows(overall, overall_classes, &rows);
  eval::PrintTable(std::cout, rows);
  PrintClassNote(std::cout, per_class);
  if (!o.json.empty()) {
    nlohmann::json j = eval::EvaluationToJson(metrics, overall);
    for (const auto& s : seqs) j["sequences"][s.metrics.name]["per_class"] = eval::PerClassToJson(s.per_class);
    j["OVERALL"]["per_class"] = eval::PerClassToJson(overall_classes);
    WriteJson(o.json, j);
  }
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Score tracker output against ground truth: HOTA, DetA, AssA, LocA, DetRe, DetPr, AssRe, AssPr "
      "(TrackEval), MOTA, MOTP, MODA, TP, FN, FP, IDSW, Frag, MT, PT, ML (CLEAR), IDF1, IDP, IDR, IDTP, "
      "IDFN, IDFP (identity) and EAO with original-UID and any-UID credit (docs/metrics.md).\n"
      "One sequence: --gt GT.txt --tracks TRACKS.txt. Many: --gt-dir DIR --tracks-dir DIR, where DIR of "
      "--gt-dir holds SEQ/gt/gt.txt per sequence (MOTChallenge layout) and --tracks-dir holds SEQ.txt "
      "per sequence; an OVERALL row combines them (counts summed, as TrackEval).\n"
      "Files are MOTChallenge CSV (gt: frame,id,x,y,w,h,consider,class,visibility; tracks: "
      "frame,id,x,y,w,h[,conf[,class,...]]). Ground-truth rows with consider 0 are not targets: they and "
      "the tracker boxes matched to them (IoU >= 0.5) are left out. An empty tracker file is valid (all "
      "misses). Beside the class-agnostic scores, each class is scored on its own (gt class column "
      "against the tracker rows' class, column 8) when the tracker rows carry a class.\n"
      "--events SEQ/events.csv (one sequence) adds the per-event scorecard: for each event, whether each "
      "concerned entity kept its track id across it (by the CLEAR matching), frames until tracked again, "
      "id switches and new false tracks in its window; then per event kind and per parameter bin.\n"
      "A table goes to stdout; --json writes every metric (one sequence: an object of metrics; many: "
      "{\"sequences\": {SEQ: metrics}, \"OVERALL\": metrics}; per class under \"per_class\", the "
      "scorecard under \"scorecard\"). Bad input: FILE:LINE: error: ... on stderr and exit code 2.");
  cmd->add_option("--gt", o->gt, "ground-truth file of one sequence (e.g. SEQ/gt/gt.txt)");
  cmd->add_option("--tracks", o->tracks, "tracker output for that sequence");
  cmd->add_option("--gt-dir", o->gt_dir, "directory holding SEQ/gt/gt.txt for each sequence SEQ");
  cmd->add_option("--tracks-dir", o->tracks_dir, "directory holding SEQ.txt for each sequence SEQ");
  cmd->add_option("--json", o->json, "also write all metrics, per-alpha arrays and EAO curves as JSON");
  cmd->add_option("--events", o->events,
                  "event truth of the sequence (SEQ/events.csv, docs/sequence.md): adds the per-event "
                  "scorecard (docs/metrics.md)");
  cmd->add_option("--event-look-back", o->scorecard.look_back_frames,
                  "frames before an event searched for the entity's track id before it")
      ->check(IntegerIn(0, 100000))
      ->capture_default_str();
  cmd->add_option("--event-look-ahead", o->scorecard.look_ahead_frames,
                  "frames after an event searched for its track id after it (also the end of the "
                  "window for id switches and new tracks)")
      ->check(IntegerIn(0, 100000))
      ->capture_default_str();
  cmd->callback([o] { RunEval(*o); });
}

}  // namespace skytrack::app
