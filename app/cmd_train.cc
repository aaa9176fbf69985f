// skytrack train reid: trains a re-identification network and writes MODEL.pt + MODEL.json.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "core/error.h"
#include "core/progress.h"
#include "learn/reid_dataset.h"
#include "learn/reid_eval.h"
#include "learn/train.h"
#include "tracker/learned/siamese.h"

#ifndef SKYTRACK_SCENES_DIR
#define SKYTRACK_SCENES_DIR "scenes"
#endif

namespace skytrack::app {
namespace {

namespace fs = std::filesystem;

}  // namespace

nlohmann::json ReadDatasetManifest(const std::string& data_dir) {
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

std::string TrackletDatasetCommand(const std::string& data_dir, const nlohmann::json& manifest) {
  if (!manifest.is_object() || !manifest.contains("options")) return "";
  const nlohmann::json& d = manifest["options"];
  std::ostringstream c;
  c << "skytrack dataset tracklets --out " << data_dir << " --sequences " << d.value("sequences", 0)
    << " --seed " << d.value("seed", 0) << " --frames " << d.value("frames", 0) << " --width "
    << d.value("width_px", 0) << " --height " << d.value("height_px", 0)
    << " --validation-fraction " << d.value("validation_fraction", 0.0) << " --test-fraction "
    << d.value("test_fraction", 0.0) << (d.value("write_images", false) ? " --images" : "");
  return c.str();
}

namespace {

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

// The command that made the dataset, from its manifest's options ("" without a manifest).
std::string DatasetCommand(const std::string& data_dir) {
  const nlohmann::json m = ReadDatasetManifest(data_dir);
  if (m.is_null() || !m.contains("options")) return "";
  const auto& op = m["options"];
  std::string cmd = "skytrack dataset reid --out " + data_dir;
  for (const auto& [flag, key] : std::vector<std::pair<std::string, std::string>>{
           {"--identities", "identities"}, {"--seed", "seed"}, {"--cameras", "cameras"},
           {"--group-size", "group_size"}, {"--frames", "frames"},
           {"--chips-per-camera", "chips_per_camera"}, {"--width", "width_px"},
           {"--height", "height_px"}, {"--lookalike-fraction", "lookalike_fraction"},
           {"--vehicle-fraction", "vehicle_fraction"}, {"--looks", "looks"},
           {"--camera-draw", "camera_draw"}, {"--lookalikes", "lookalikes"}})
    if (op.contains(key))
      cmd += " " + flag + " " + (op[key].is_string() ? op[key].get<std::string>() : op[key].dump());
  return cmd;
}

std::string TrainCommand(const learn::TrainOptions& o) {
  std::ostringstream lr, down, bmin, bmax, smooth, erase, wd;
  wd << o.weight_decay;
  smooth << o.label_smoothing;
  erase << o.random_erasing;
  lr << o.learning_rate;
  down << o.downscale_fraction;
  bmin << o.brightness_min;
  bmax << o.brightness_max;
  const learn::TrainOptions defaults;
  return "skytrack train reid --arch " + o.arch + " --data " + o.data_dir + " --out " + o.out_path +
         " --epochs " + std::to_string(o.epochs) + " --seed " + std::to_string(o.seed) +
         " --threads " + std::to_string(o.threads) + " --p " + std::to_string(o.p) + " --k " +
         std::to_string(o.k) + " --lr " + lr.str() + " --input-px " + std::to_string(o.input_px) +
         (o.downscale_fraction != defaults.downscale_fraction ? " --downscale-fraction " + down.str() : "") +
         (o.brightness_min != defaults.brightness_min ? " --brightness-min " + bmin.str() : "") +
         (o.brightness_max != defaults.brightness_max ? " --brightness-max " + bmax.str() : "") +
         (o.input_norm != defaults.input_norm ? " --input-norm " + o.input_norm : "") +
         (o.base_channels != defaults.base_channels ? " --base-channels " + std::to_string(o.base_channels) : "") +
         (o.extra_blocks != defaults.extra_blocks ? " --extra-blocks " + std::to_string(o.extra_blocks) : "") +
         (o.label_smoothing != defaults.label_smoothing ? " --label-smoothing " + smooth.str() : "") +
         (o.random_erasing != defaults.random_erasing ? " --random-erasing " + erase.str() : "") +
         (o.camera_balanced ? " --camera-balanced" : "") +
         (o.weight_decay != defaults.weight_decay ? " --weight-decay " + wd.str() : "") +
         (o.lr_schedule != defaults.lr_schedule ? " --lr-schedule " + o.lr_schedule : "") +
         (o.max_steps > 0 ? " --max-steps " + std::to_string(o.max_steps) : "");
}

void RunTrain(const learn::TrainOptions& o, bool quiet) {
  // On a terminal a bar over all steps with the epoch and loss; otherwise (a log file) one line
  // per epoch with the epoch's mean loss; nothing with --quiet.
  Progress bar("train", "steps", ProgressStyleFor(quiet));
  double epoch_sum = 0;
  int epoch_n = 0;
  std::function<void(const learn::TrainProgress&)> progress = [&](const learn::TrainProgress& p) {
    epoch_sum += p.loss;
    ++epoch_n;
    if (bar.style() == ProgressStyle::kTerminal) {
      char extra[96];
      std::snprintf(extra, sizeof extra, "epoch %d/%d loss %.4f", p.epoch, p.epochs, p.loss);
      const long total = long(p.steps_per_epoch) * p.epochs;
      const long done = long(p.steps_per_epoch) * (p.epoch - 1) + p.step;
      bar.Update(done, total, extra);
    } else if (bar.style() == ProgressStyle::kLines && p.step == p.steps_per_epoch) {
      std::fprintf(stderr, "train: epoch %d/%d loss %.4f (mean of %d steps)  %s elapsed, %s left\n",
                   p.epoch, p.epochs, epoch_sum / epoch_n, epoch_n,
                   FormatDuration(p.elapsed_s).c_str(), FormatDuration(p.remaining_s).c_str());
      std::fflush(stderr);
    }
    if (p.step == p.steps_per_epoch) epoch_sum = 0, epoch_n = 0;
  };
  const learn::TrainResult r = learn::TrainReid(o, progress);

  // The card: what was trained, on what, how it scores and how its distances calibrate.
  const auto embedder = tracker::learned::ChipEmbedder::Load(o.out_path, o.threads);
  nlohmann::json card = {
      {"format", "skytrack-reid-card-1"},
      {"model", fs::path(o.out_path).filename().string()},
      {"arch", o.arch},
      {"parameters", embedder->parameters()},
      {"embedding_dim", o.embedding_dim},
      {"input_px", o.input_px},
      {"downscale_fraction", o.downscale_fraction},
      {"brightness", {{"min", o.brightness_min}, {"max", o.brightness_max}}},
      {"input_norm", o.input_norm},
      {"backbone", {{"base_channels", o.base_channels}, {"extra_blocks", o.extra_blocks}}},
      {"heads", o.arch == "attention" ? nlohmann::json(o.heads) : nlohmann::json(nullptr)},
      {"distance", "euclidean"},
      {"input", o.input_norm == "fixed"
                    ? "100x100 8-bit BGR chip, tracker::CutChipPixels, scaled (pixel / 255 - 0.45) / 0.25"
                : o.input_norm == "frame-grey-world"
                    ? "100x100 8-bit BGR chip, tracker::CutChipPixels, each channel times 100 / the frame's "
                      "mean of it (tracker::BalanceChipToFrame), scaled (pixel / 255 - 0.45) / 0.25"
                    : "100x100 8-bit BGR chip, tracker::CutChipPixels, pixel / 255 divided by the chip's "
                      "mean, then (ratio - 1) * 1.8"},
      {"data", {{"dir", o.data_dir}, {"manifest", ReadDatasetManifest(o.data_dir)}}},
      {"epochs", o.epochs},
      {"seed", o.seed},
      {"threads", o.threads},
      {"blas", BlasDescription(r.blas)},
      {"batch", {{"p", o.p}, {"k", o.k}}},
      {"optimizer", {{"name", "adam"}, {"learning_rate", o.learning_rate},
                     {"weight_decay", o.weight_decay},
                     {"decay", o.lr_schedule == "cosine" ? "cosine to 1 % over all steps" : "x0.1 after 70 % of epochs"}}},
      {"augmentation", {{"random_erasing", o.random_erasing}, {"camera_balanced", o.camera_balanced}}},
      {"loss", {{"triplet_margin", o.margin}, {"label_smoothing", o.label_smoothing}, {"epoch_mean", r.epoch_loss},
                {"first_step", r.step_loss.empty() ? 0.0 : r.step_loss.front()},
                {"last_step", r.step_loss.empty() ? 0.0 : r.step_loss.back()}}},
      {"training", {{"steps", r.steps}, {"identities", r.training_identities},
                    {"chips", r.training_chips}, {"chips_with_mask", r.training_masks},
                    {"seconds", r.seconds},
                    {"chips_per_s", r.chips_per_s}}}};
  card["commands"] = {{"dataset", DatasetCommand(o.data_dir)}, {"train", TrainCommand(o)}};
  card["eval"] = learn::ToJson(learn::EvaluateReidModel(*embedder, o.data_dir));
  {
    // How well it fits its own training identities (the validation identities left out).
    std::set<int> validation_ids;
    for (const auto& v : r.validation) validation_ids.insert(v.identity);
    card["fit"] = learn::ToJson(learn::EvaluateOnTrainingSplit(*embedder, o.data_dir, validation_ids));
  }
  {
    // The small fixed dataset a test re-scores the shipped model on (learn::CheckDatasetOptions).
    const std::string check_dir = o.out_path + ".check";
    const learn::ReidDatasetOptions check = learn::CheckDatasetOptions(check_dir, SKYTRACK_SCENES_DIR);
    learn::GenerateReidDataset(check);
    const learn::ReidEvaluation e = learn::EvaluateReidModel(*embedder, check_dir);
    card["check"] = {{"dataset", {{"identities", check.identities}, {"seed", check.seed},
                                  {"cameras", check.cameras}, {"looks", check.looks}}},
                     {"rank1", e.all.rank1}, {"mAP", e.all.mAP}};
    std::error_code ec;
    fs::remove_all(check_dir, ec);
  }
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
  const std::string card_path = tracker::learned::CardPathOf(o.out_path);  // where the comparator reads it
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
            << e["mAP"].get<double>() << ", training identities rank1 " << card["fit"]["rank1"].get<double>()
            << " mAP " << card["fit"]["mAP"].get<double>() << "\n";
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
  reid->add_option("--downscale-fraction", o->downscale_fraction,
                   "share of training chips shrunk to 12-40 px and back (a farther target)")
      ->capture_default_str();
  reid->add_option("--brightness-min", o->brightness_min,
                   "lighting augmentation: smallest brightness factor")->capture_default_str();
  reid->add_option("--brightness-max", o->brightness_max,
                   "lighting augmentation: largest brightness factor")->capture_default_str();
  reid->add_option("--input-norm", o->input_norm,
                   "fixed (scaled chip), chip-brightness (each chip divided by its mean "
                   "brightness), chip-colour (by its mean per channel) or frame-grey-world (each "
                   "chip balanced by its frame's mean colour: invariant to the frame's light and tint)")->capture_default_str();
  reid->add_option("--input-px", o->input_px,
                   "side the 100x100 chip is area-averaged to inside the network (32-100)")
      ->capture_default_str();
  reid->add_option("--base-channels", o->base_channels,
                   "backbone width: blocks of N, 2N, 4N, 4N channels (8-128)")->capture_default_str();
  reid->add_option("--extra-blocks", o->extra_blocks,
                   "backbone depth: more 4N-channel blocks at the last resolution (0-4)")
      ->capture_default_str();
  reid->add_option("--label-smoothing", o->label_smoothing,
                   "label smoothing of the identity cross-entropy, [0, 0.5)")->capture_default_str();
  reid->add_option("--random-erasing", o->random_erasing,
                   "share of training chips with a random rectangle erased (an occluder), [0, 1]")
      ->capture_default_str();
  reid->add_flag("--camera-balanced", o->camera_balanced,
                 "an identity's K chips of a batch from as many of its cameras as it has");
  reid->add_option("--weight-decay", o->weight_decay, "Adam's L2 weight decay, [0, 1)")->capture_default_str();
  reid->add_option("--lr-schedule", o->lr_schedule,
                   "step (x0.1 for the last 30 % of the epochs) or cosine (down to 1 % over all steps)")
      ->capture_default_str();
  reid->add_option("--max-steps", o->max_steps, "stop after this many steps (0: no limit)")
      ->capture_default_str();
  auto quiet = std::make_shared<bool>(false);
  reid->add_flag("--quiet", *quiet, "No progress on stderr (default: a bar on a terminal, a line "
                                    "per epoch otherwise)");
  reid->callback([o, quiet] { RunTrain(*o, *quiet); });
  AddTrainDeepEkfSubcommand(*train);
}

}  // namespace skytrack::app
