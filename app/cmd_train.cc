// skytrack train reid: trains a re-identification network and writes MODEL.pt + MODEL.json.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "core/error.h"
#include "learn/reid_eval.h"
#include "learn/train.h"

namespace skytrack::app {
namespace {

namespace fs = std::filesystem;

std::string CardPath(const std::string& model_path) {
  fs::path p(model_path);
  return p.replace_extension(".json").string();
}

nlohmann::json ReadManifest(const std::string& data_dir) {
  const fs::path path = fs::path(data_dir) / "manifest.json";
  if (!fs::is_regular_file(path)) return nullptr;
  std::ifstream in(path);
  try {
    nlohmann::json m;
    in >> m;
    nlohmann::json out = {{"path", fs::absolute(path).lexically_normal().string()}};
    for (const char* key : {"format", "options", "summary"})
      if (m.contains(key)) out[key] = m[key];
    return out;
  } catch (const std::exception& e) {
    throw InputError(path.string(), std::string("not valid JSON: ") + e.what());
  }
}

// torch's BLAS interface and the library it resolved to in this process (Debian's libtorch
// calls the generic libblas.so.3, which libopenblas0-openmp switches system-wide).
std::string BlasDescription(const std::string& torch_blas) {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const size_t at = line.find('/');
    if (at == std::string::npos) continue;
    const std::string path = line.substr(at);
    const std::string name = fs::path(path).filename().string();
    if (name.find("blas") != std::string::npos && name.find("cublas") == std::string::npos)
      return torch_blas + " (" + path + ")";
  }
  return torch_blas;
}

void RunTrain(const learn::TrainOptions& o) {
  std::function<void(const learn::TrainProgress&)> progress;
  if (ProgressWanted())
    progress = [](const learn::TrainProgress& p) {
      std::fprintf(stderr, "\rtrain: epoch %d/%d step %d/%d loss %.4f  %.0f s left   ", p.epoch,
                   p.epochs, p.step, p.steps_per_epoch, p.loss, p.remaining_s);
      std::fflush(stderr);
    };
  const learn::TrainResult r = learn::TrainReid(o, progress);
  if (progress) std::fprintf(stderr, "\n");

  // The card: what was trained, on what, how it scores and how its distances calibrate.
  const auto embedder = tracker::learned::ChipEmbedder::Load(o.out_path, o.threads);
  nlohmann::json card = {
      {"format", "skytrack-reid-card-1"},
      {"model", fs::path(o.out_path).filename().string()},
      {"arch", o.arch},
      {"parameters", embedder->parameters()},
      {"embedding_dim", o.embedding_dim},
      {"heads", o.arch == "attention" ? nlohmann::json(o.heads) : nlohmann::json(nullptr)},
      {"distance", "euclidean"},
      {"input", "100x100 8-bit BGR chip, tracker::CutChipPixels, scaled (pixel / 255 - 0.45) / 0.25"},
      {"data", {{"dir", o.data_dir}, {"manifest", ReadManifest(o.data_dir)}}},
      {"epochs", o.epochs},
      {"seed", o.seed},
      {"threads", o.threads},
      {"blas", BlasDescription(r.blas)},
      {"batch", {{"p", o.p}, {"k", o.k}}},
      {"optimizer", {{"name", "adam"}, {"learning_rate", o.learning_rate},
                     {"weight_decay", o.weight_decay}, {"decay", "x0.1 after 70 % of epochs"}}},
      {"loss", {{"triplet_margin", o.margin}, {"epoch_mean", r.epoch_loss},
                {"first_step", r.step_loss.empty() ? 0.0 : r.step_loss.front()},
                {"last_step", r.step_loss.empty() ? 0.0 : r.step_loss.back()}}},
      {"training", {{"steps", r.steps}, {"identities", r.training_identities},
                    {"chips", r.training_chips}, {"seconds", r.seconds},
                    {"chips_per_s", r.chips_per_s}}}};
  card["eval"] = learn::ToJson(learn::EvaluateReidModel(*embedder, o.data_dir));
  if (r.validation.size() >= 2) {
    std::set<int> ids;
    for (const auto& v : r.validation) ids.insert(v.identity);
    if (ids.size() >= 2) {
      nlohmann::json cal = learn::ToJson(learn::CalibrateDistances(*embedder, r.validation));
      cal["validation_identities"] = ids.size();
      cal["validation_chips"] = r.validation.size();
      card["calibration"] = cal;
    }
  }
  if (!card.contains("calibration")) card["calibration"] = nullptr;
  const std::string card_path = CardPath(o.out_path);
  {
    std::ofstream out(card_path + ".tmp", std::ios::binary);
    out << card.dump(2) << '\n';
    out.flush();
    if (!out) throw InputError(card_path, "cannot write the model card");
  }
  fs::rename(card_path + ".tmp", card_path);
  const auto& e = card["eval"];
  std::cout << "wrote " << o.out_path << " and " << card_path << ": " << r.steps << " steps, "
            << r.chips_per_s << " chips/s, test rank1 " << e["rank1"].get<double>() << " mAP "
            << e["mAP"].get<double>() << "\n";
}

}  // namespace

void AddTrainCommand(CLI::App& app) {
  CLI::App* train = app.add_subcommand("train", "Train learned comparators");
  train->require_subcommand(1);
  auto o = std::make_shared<learn::TrainOptions>();
  CLI::App* reid = train->add_subcommand(
      "reid",
      "Train a Siamese re-identification network (plain or attention) on a Market-1501-layout "
      "folder: PK batches, batch-hard triplet + identity cross-entropy, augmentation. Writes "
      "MODEL.pt after each epoch and the model card MODEL.json (test-split scores, distance "
      "calibration on held-out training identities).");
  reid->add_option("--arch", o->arch, "plain or attention")->capture_default_str();
  reid->add_option("--data", o->data_dir, "dataset folder (Market-1501 layout)")->required();
  reid->add_option("--out", o->out_path, "model file MODEL.pt (card: MODEL.json)")->required();
  reid->add_option("--epochs", o->epochs, "epochs")->capture_default_str();
  reid->add_option("--seed", o->seed, "random seed")->capture_default_str();
  reid->add_option("--threads", o->threads, "libtorch threads")->capture_default_str();
  reid->add_option("--p", o->p, "identities per batch")->capture_default_str();
  reid->add_option("--k", o->k, "chips per identity in a batch")->capture_default_str();
  reid->add_option("--lr", o->learning_rate, "Adam learning rate")->capture_default_str();
  reid->add_option("--max-steps", o->max_steps, "stop after this many steps (0: no limit)")
      ->capture_default_str();
  reid->callback([o] { RunTrain(*o); });
}

}  // namespace skytrack::app
