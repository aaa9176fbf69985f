// skytrack eval-reid: a re-identification model scored under the Market-1501 protocol.
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "core/error.h"
#include "core/file_io.h"
#include "learn/reid_eval.h"

namespace skytrack::app {
namespace {

constexpr int kRankedTop = 5;  // gallery entries per query in --ranked

struct EvalReidArgs {
  std::string model, data, json, ranked, split = "test";
  int threads = 1;
};

void Print(const std::string& label, const eval::ReidScores& s) {
  std::cout << std::fixed << std::setprecision(4) << label << ": rank1 " << s.rank1 << "  rank5 "
            << s.rank5 << "  rank10 " << s.rank10 << "  mAP " << s.mAP << "  (" << s.queries
            << " queries)\n";
}

void RunEvalReid(const EvalReidArgs& a) {
  const auto embedder = tracker::learned::ChipEmbedder::Load(a.model, a.threads);
  std::vector<learn::RankedQuery> ranked;
  std::vector<learn::RankedQuery>* r = a.ranked.empty() ? nullptr : &ranked;
  const learn::ReidEvaluation e = a.split == "train"
                                      ? learn::EvaluateOnTrainingSplit(*embedder, a.data, {}, r, kRankedTop)
                                      : learn::EvaluateReidModel(*embedder, a.data, r, kRankedTop);
  if (e.colour_reference != "none" && e.colour_reference != "frame")
    std::cerr << "eval-reid: " << e.without_frame_colour << " chips have no row in " << a.data
              << "/frame_colour.csv: each is balanced by its own mean colour instead\n";
  Print("all", e.all);
  if (e.lookalike) Print("lookalike", *e.lookalike);
  for (const auto& [band, scores] : e.by_size) Print("size " + band, scores);
  // Each file whole or not at all (a reader never sees half of one; core/file_io.h).
  if (!a.json.empty()) {
    nlohmann::json j = learn::ToJson(e);
    j["model"] = a.model;
    j["data"] = a.data;
    j["split"] = a.split;
    WriteFileAtomically(a.json, j.dump(2) + '\n');
  }
  if (!a.ranked.empty()) {
    std::ostringstream out;
    out << "query,first_good_rank,average_precision";
    for (int k = 1; k <= kRankedTop; ++k) out << ",top" << k << ",distance" << k;
    out << '\n' << std::setprecision(6) << std::defaultfloat;
    for (const auto& q : ranked) {
      out << q.query << ',' << q.first_good_rank << ',' << q.average_precision;
      for (int k = 0; k < kRankedTop; ++k) {
        if (k < static_cast<int>(q.top.size())) out << ',' << q.top[size_t(k)].first << ',' << q.top[size_t(k)].second;
        else out << ",,";
      }
      out << '\n';
    }
    WriteFileAtomically(a.ranked, out.str());
  }
}

}  // namespace

void AddEvalReidCommand(CLI::App& app) {
  auto a = std::make_shared<EvalReidArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval-reid",
      "Score a re-identification model on a Market-1501-layout folder (query/ against "
      "bounding_box_test/, same identity and camera left out): CMC rank-1/5/10 and mAP, and the "
      "same for the look-alike identities named in manifest.json.");
  cmd->add_option("--model", a->model, "MODEL.pt")->required();
  cmd->add_option("--data", a->data, "dataset folder (Market-1501 layout)")->required();
  cmd->add_option("--json", a->json, "write the scores as JSON (fractions)");
  cmd->add_option("--ranked", a->ranked,
                  "write every query's ranking as CSV: first good rank, AP, and its 5 nearest "
                  "non-junk gallery entries with their distances");
  cmd->add_option("--split", a->split,
                  "test (query/ against bounding_box_test/) or train (the training identities: per "
                  "identity and camera the middle chip is a query, the other chips the gallery)")
      ->check(CLI::IsMember({"test", "train"}))
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "libtorch threads")->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->callback([a] { RunEvalReid(*a); });
}

}  // namespace skytrack::app
