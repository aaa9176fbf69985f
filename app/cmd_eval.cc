// skytrack eval: HOTA, CLEAR MOT, identity metrics and EAO of tracker output against ground truth.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "eval/evaluate.h"

namespace skytrack::app {
namespace {

namespace fs = std::filesystem;

struct EvalOptions {
  std::string gt, tracks, gt_dir, tracks_dir, json;
};

// A sequence's name from its gt path: SEQ for SEQ/gt/gt.txt or SEQ/gt.txt, else the file's stem.
std::string SequenceName(const std::string& gt_path) {
  const fs::path p = fs::absolute(fs::path(gt_path)).lexically_normal();
  if (p.filename() != "gt.txt") return p.stem().string();
  fs::path dir = p.parent_path();
  if (dir.filename() == "gt") dir = dir.parent_path();
  return dir.filename().empty() ? p.stem().string() : dir.filename().string();
}

eval::SequenceMetrics EvaluateFiles(const std::string& name, const std::string& gt_path,
                                    const std::string& tracks_path) {
  eval::SequenceInput in;
  in.name = name;
  in.gt_source = gt_path;
  in.tracks_source = tracks_path;
  in.gt = ReadGroundTruth(gt_path);
  in.tracks = ReadTracks(tracks_path);
  return eval::EvaluateSequence(in);
}

// gt-dir/SEQ/gt/gt.txt for every SEQ (sorted by name), paired with tracks-dir/SEQ.txt.
std::vector<eval::SequenceMetrics> EvaluateDirectories(const std::string& gt_dir,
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
  std::vector<eval::SequenceMetrics> out;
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
  if (single) {
    const eval::SequenceMetrics m = EvaluateFiles(SequenceName(o.gt), o.gt, o.tracks);
    eval::PrintTable(std::cout, {&m});
    if (!o.json.empty()) {
      nlohmann::json j = eval::MetricsToJson(m);
      j["sequence"] = m.name;
      WriteJson(o.json, j);
    }
    return;
  }
  const std::vector<eval::SequenceMetrics> seqs = EvaluateDirectories(o.gt_dir, o.tracks_dir);
  const eval::SequenceMetrics overall = eval::CombineSequences(seqs);
  std::vector<const eval::SequenceMetrics*> rows;
  for (const auto& s : seqs) rows.push_back(&s);
  rows.push_back(&overall);
  eval::PrintTable(std::cout, rows);
  if (!o.json.empty()) WriteJson(o.json, eval::EvaluationToJson(seqs, overall));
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
      "frame,id,x,y,w,h[,conf,...]). Ground-truth rows with consider 0 are not targets: they and the "
      "tracker boxes matched to them (IoU >= 0.5) are left out. An empty tracker file is valid (all "
      "misses). A table goes to stdout; --json writes every metric (one sequence: an object of metrics; "
      "many: {\"sequences\": {SEQ: metrics}, \"OVERALL\": metrics}). Bad input: FILE:LINE: error: ... "
      "on stderr and exit code 2.");
  cmd->add_option("--gt", o->gt, "ground-truth file of one sequence (e.g. SEQ/gt/gt.txt)");
  cmd->add_option("--tracks", o->tracks, "tracker output for that sequence");
  cmd->add_option("--gt-dir", o->gt_dir, "directory holding SEQ/gt/gt.txt for each sequence SEQ");
  cmd->add_option("--tracks-dir", o->tracks_dir, "directory holding SEQ.txt for each sequence SEQ");
  cmd->add_option("--json", o->json, "also write all metrics, per-alpha arrays and EAO curves as JSON");
  cmd->callback([o] { RunEval(*o); });
}

}  // namespace skytrack::app
