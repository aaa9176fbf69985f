// skytrack train deepekf (MODEL.pt + its card MODEL.json) and skytrack eval-deepekf.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/progress.h"
#include "learn/deepekf_eval.h"
#include "learn/deepekf_train.h"
#include "learn/tracklets.h"
#include "tracker/configurations.h"
#include "tracker/learned/deepekf_model.h"
#include "tracker/learned/siamese.h"

#ifndef SKYTRACK_SCENES_DIR
#define SKYTRACK_SCENES_DIR "scenes"
#endif

namespace skytrack::app {
namespace {

namespace fs = std::filesystem;

std::string DatasetCommand(const std::string& data_dir, const nlohmann::json& manifest) {
  if (manifest.is_null() || !manifest.contains("options")) return "";
  const auto& op = manifest["options"];
  std::string cmd = "skytrack dataset tracklets --out " + data_dir;
  for (const auto& [flag, key] : std::vector<std::pair<std::string, std::string>>{
           {"--sequences", "sequences"}, {"--seed", "seed"}, {"--frames", "frames"},
           {"--width", "width_px"}, {"--height", "height_px"},
           {"--road-fraction", "road_fraction"}, {"--hill-fraction", "hill_fraction"},
           {"--small-fraction", "small_fraction"}})
    if (op.contains(key)) cmd += " " + flag + " " + op[key].dump();
  if (op.contains("write_images") && op["write_images"].is_boolean() && op["write_images"].get<bool>())
    cmd += " --images";
  return cmd;
}

std::string TrainCommand(const learn::DeepEkfTrainOptions& o) {
  std::ostringstream s;
  s << "skytrack train deepekf --data " << o.data_dir << " --out " << o.out_path << " --reid-model "
    << o.reid_model << " --epochs " << o.epochs << " --steps-per-epoch " << o.steps_per_epoch
    << " --batch " << o.batch << " --lr " << o.learning_rate << " --box-weight " << o.box_weight
    << " --hidden " << o.config.hidden << " --latent " << o.config.latent << " --seed " << o.seed
    << " --threads " << o.threads;
  if (o.max_steps > 0) s << " --max-steps " << o.max_steps;
  return s.str();
}

// The card's "calibration" (tracker/learned/deepekf.h DeepEkfLlrMap reads "llr").
nlohmann::json CalibrationJson(const learn::DeepEkfTrainResult& r) {
  nlohmann::json c = {
      {"llr", {{"form", "a + b * latent_log_likelihood + box_weight * box_centre_log_density"},
               {"a", r.llr_a},
               {"b", r.llr_b},
               {"box_weight", r.llr_box_weight}}},
      {"true_candidates", r.calibration_true},
      {"other_candidates", r.calibration_other},
      {"split", "validation"}};
  // What deepekf.clutter_null reads: the other candidates' log density around the anchor
  // (per squared anchor box height), mean over the validation samples.
  if (std::isfinite(r.negatives_log_density))
    c["llr"]["negatives_log_density"] = r.negatives_log_density;
  // What deepekf.horizon_level reads: the true candidates' latent level c0 + c1 ln h and the
  // calibration against it.
  if (std::isfinite(r.level_c0))
    c["llr"]["horizon_level"] = {{"form", "a + b * (latent_log_likelihood - c0 - c1 * ln(max(1, horizon_frames))) + box_weight * box_centre_log_density"},
                                 {"c0", r.level_c0},
                                 {"c1", r.level_c1},
                                 {"a", r.level_a},
                                 {"b", r.level_b}};
  return c;
}

std::string ResolveModel(const std::string& path) {
  if (path.empty() || fs::exists(path)) return path;
  const fs::path in_models = fs::path(tracker::DefaultModelsDir()) / path;
  return fs::exists(in_models) ? in_models.string() : path;
}

void RunTrainDeepEkf(learn::DeepEkfTrainOptions o, bool quiet, bool skip_eval) {
  o.reid_model = ResolveModel(o.reid_model);
  Progress bar("train", "steps", ProgressStyleFor(quiet));
  Progress prep("embed", "sequences", ProgressStyleFor(quiet));
  std::function<void(const learn::DeepEkfTrainProgress&)> progress =
      [&](const learn::DeepEkfTrainProgress& p) {
        if (p.preparing) {
          prep.Update(p.prepared, p.to_prepare);
          return;
        }
        if (p.epoch_done) {
          if (bar.style() == ProgressStyle::kQuiet) return;
          if (bar.style() == ProgressStyle::kTerminal) std::fputc('\n', stderr);
          std::fprintf(stderr,
                       "train: epoch %d/%d loss %.4f, validation association accuracy %.3f loss "
                       "%.4f  %s elapsed, %s left\n",
                       p.epoch, p.epochs, p.loss, p.validation_accuracy, p.validation_loss,
                       FormatDuration(p.elapsed_s).c_str(), FormatDuration(p.remaining_s).c_str());
          std::fflush(stderr);
          return;
        }
        if (bar.style() == ProgressStyle::kTerminal) {
          char extra[96];
          std::snprintf(extra, sizeof extra, "epoch %d/%d loss %.4f", p.epoch, p.epochs, p.loss);
          bar.Update(long(p.steps_per_epoch) * (p.epoch - 1) + p.step,
                     long(p.steps_per_epoch) * p.epochs, extra);
        }
      };
  const learn::DeepEkfTrainResult r = learn::TrainDeepEkf(o, progress);
  const auto model = tracker::learned::DeepEkfModel::Load(o.out_path, o.threads);
  const tracker::learned::DeepEkfConfig& c = model->config();
  const nlohmann::json manifest = ReadDatasetManifest(o.data_dir);
  nlohmann::json card = {
      {"format", "skytrack-deepekf-card-1"},
      {"model", fs::path(o.out_path).filename().string()},
      {"parameters", model->parameters()},
      {"config", {{"hidden", c.hidden}, {"latent", c.latent}, {"embedding_dim", c.embedding_dim},
                  {"embedding_proj", c.embedding_proj}, {"context_channels", c.context_channels},
                  {"max_steps", c.max_steps}, {"max_horizon", c.max_horizon}}},
      {"reid_model", fs::path(o.reid_model).filename().string()},
      {"input", {{"step_features", tracker::learned::kStepFeatures},
                 {"decoder_features", tracker::learned::kDecoderFeatures},
                 {"context", "64x64 8-bit BGR, tracker::CutContextPixels, scaled (pixel / 255 - 0.45) / 0.25"},
                 {"features", "tracker/learned/deepekf_features.h"}}},
      {"data", {{"dir", o.data_dir}, {"manifest", manifest}}},
      {"epochs", o.epochs},
      {"steps_per_epoch", o.steps_per_epoch},
      {"batch", o.batch},
      {"max_candidates", o.max_candidates},
      {"seed", o.seed},
      {"threads", o.threads},
      {"blas", r.blas},
      {"optimizer", {{"name", "adam"}, {"learning_rate", o.learning_rate},
                     {"decay", "x0.1 after 70 % of epochs"}, {"clip_grad_norm", 5}}},
      {"loss", {{"box_weight", o.box_weight}, {"epoch_mean", r.epoch_loss},
                {"epoch_association", r.epoch_association_loss}, {"epoch_box_nll", r.epoch_box_loss},
                {"first_steps", r.first_steps_loss},
                {"validation_accuracy", r.validation_accuracy},
                {"validation_loss", r.validation_loss}}},
      {"training", {{"steps", r.steps}, {"train_sequences", r.train_sequences},
                    {"validation_sequences", r.validation_sequences},
                    {"prepare_seconds", r.prepare_seconds}, {"train_seconds", r.train_seconds}}},
      {"calibration", CalibrationJson(r)}};
  card["commands"] = {{"dataset", DatasetCommand(o.data_dir, manifest)}, {"train", TrainCommand(o)}};
  const std::string card_path = tracker::learned::CardPathOf(o.out_path);
  WriteFileAtomically(card_path, card.dump(2) + "\n");  // usable before the evaluations finish
  if (!skip_eval) {
    learn::DeepEkfEvalOptions e;
    e.model = o.out_path;
    e.reid_model = o.reid_model;
    e.data_dir = o.data_dir;
    e.threads = o.threads;
    const learn::DeepEkfEvalResult er = learn::EvaluateDeepEkf(e);
    card["eval"] = learn::ToJson(er);
    card["eval"]["split"] = "test";
    card["eval"]["samples"] = e.samples;
    card["eval"]["seed"] = e.seed;
    card["eval"]["seconds"] = er.seconds;
    std::cout << learn::FormatTable(er);
    // The small fixed set a test re-scores the shipped model on.
    const std::string check_dir = o.out_path + ".check";
    const learn::TrackletDatasetOptions cd = learn::DeepEkfCheckDatasetOptions(check_dir, SKYTRACK_SCENES_DIR);
    learn::GenerateTrackletDataset(cd);
    const learn::DeepEkfEvalResult ce =
        learn::EvaluateDeepEkf(learn::DeepEkfCheckEvalOptions(o.out_path, o.reid_model, check_dir));
    card["check"] = {{"dataset", {{"sequences", cd.sequences}, {"seed", cd.seed}, {"frames", cd.frames},
                                  {"width_px", cd.width_px}, {"height_px", cd.height_px}}},
                     {"association_accuracy", ce.overall.at("deepekf").association_accuracy},
                     {"samples", ce.overall.at("deepekf").samples}};
    std::error_code ec;
    fs::remove_all(check_dir, ec);
    WriteFileAtomically(card_path, card.dump(2) + "\n");
  }
  std::cout << "wrote " << o.out_path << " and " << card_path << ": " << r.steps << " steps in "
            << FormatDuration(r.train_seconds) << ", validation association accuracy "
            << (r.validation_accuracy.empty() ? 0.0 : r.validation_accuracy.back()) << "\n";
}

// --calibrate-only: the trained MODEL.pt is kept; its card's calibration is refitted and the
// command recorded under commands.calibrate.
void RunRecalibrateDeepEkf(learn::DeepEkfTrainOptions o) {
  o.reid_model = ResolveModel(o.reid_model);
  const std::string card_path = tracker::learned::CardPathOf(o.out_path);
  CheckInputFileType(card_path);
  std::ifstream in(card_path);
  if (!in) throw InputError(card_path, "model card not found (--calibrate-only refits the card of a trained model)");
  nlohmann::json card = nlohmann::json::parse(in, nullptr, false);
  if (!card.is_object() || !card.contains("format"))
    throw InputError(card_path, "not a DeepEKF model card");
  const learn::DeepEkfTrainResult r = learn::RecalibrateDeepEkf(o);
  card["calibration"] = CalibrationJson(r);
  card["calibration"]["seconds"] = r.prepare_seconds;
  card["commands"]["calibrate"] = TrainCommand(o) + " --calibrate-only";
  WriteFileAtomically(card_path, card.dump(2) + "\n");
  std::cout << "wrote " << card_path << ": llr = " << r.llr_a << " + " << r.llr_b
            << " * latent + " << r.llr_box_weight << " * box (" << r.calibration_true << " true, "
            << r.calibration_other << " other candidates)\n";
  if (std::isfinite(r.level_c0))
    std::cout << "  horizon level: latent ~ " << r.level_c0 << " + " << r.level_c1
              << " ln h; llr = " << r.level_a << " + " << r.level_b << " * (latent - level) + "
              << r.llr_box_weight << " * box\n";
}

struct EvalArgs {
  learn::DeepEkfEvalOptions options;
  std::string json;
};

void RunEvalDeepEkf(EvalArgs a) {
  a.options.model = ResolveModel(a.options.model);
  if (a.options.reid_model.empty()) {
    // The card says which backbone the model was trained with.
    const std::string card = tracker::learned::CardPathOf(a.options.model);
    CheckInputFileType(card);
    std::ifstream in(card);
    nlohmann::json j;
    try {
      if (in) in >> j;
    } catch (const std::exception&) {
    }
    if (!j.is_object() || !j.contains("reid_model") || !j["reid_model"].is_string())
      throw InputError(card, "reid_model: missing (give --reid-model)");
    const fs::path beside = fs::path(a.options.model).parent_path() / j["reid_model"].get<std::string>();
    a.options.reid_model = fs::exists(beside) ? beside.string() : ResolveModel(j["reid_model"].get<std::string>());
  }
  a.options.reid_model = ResolveModel(a.options.reid_model);
  const learn::DeepEkfEvalResult r = learn::EvaluateDeepEkf(a.options);
  std::cout << learn::FormatTable(r);
  if (!a.json.empty()) {
    nlohmann::json j = learn::ToJson(r);
    j["model"] = a.options.model;
    j["data"] = a.options.data_dir;
    j["split"] = a.options.split;
    j["samples"] = a.options.samples;
    j["seed"] = a.options.seed;
    WriteFileAtomically(a.json, j.dump(2) + "\n");
  }
}

}  // namespace

void AddTrainDeepEkfSubcommand(CLI::App& train) {
  auto o = std::make_shared<learn::DeepEkfTrainOptions>();
  o->reid_model = "deepekf-reid.pt";  // what the shipped deepekf.pt reads
  CLI::App* cmd = train.add_subcommand(
      "deepekf",
      "Train DeepEKF (LSTM encoder-decoder with attention, latent-space likelihood) on a tracklet "
      "dataset (skytrack dataset tracklets). Writes MODEL.pt after each epoch and the card "
      "MODEL.json (losses, validation accuracy, calibration, the eval-deepekf table on the test "
      "split).");
  cmd->add_option("--data", o->data_dir, "tracklet dataset folder")->required();
  cmd->add_option("--out", o->out_path, "model file MODEL.pt (card: MODEL.json)")->required();
  cmd->add_option("--reid-model", o->reid_model,
                  "Siamese network for the chip embeddings (a path, or a file of models/)")
      ->capture_default_str();
  cmd->add_option("--epochs", o->epochs, "epochs")->check(IntegerIn(1, 10000))->capture_default_str();
  cmd->add_option("--steps-per-epoch", o->steps_per_epoch, "steps per epoch")
      ->check(IntegerIn(1, 1000000))->capture_default_str();
  cmd->add_option("--batch", o->batch, "samples per step")->check(IntegerIn(1, 4096))->capture_default_str();
  cmd->add_option("--max-steps", o->max_steps, "stop after this many steps (0: no limit)")
      ->check(IntegerIn(0, 100000000))->capture_default_str();
  cmd->add_option("--lr", o->learning_rate, "Adam learning rate")->check(NumberIn(1e-9, 10))
      ->capture_default_str();
  cmd->add_option("--box-weight", o->box_weight, "weight of the box head's Gaussian NLL")
      ->check(NumberIn(0, 1000))->capture_default_str();
  cmd->add_option("--hidden", o->config.hidden, "LSTM width")->check(IntegerIn(4, 1024))->capture_default_str();
  cmd->add_option("--latent", o->config.latent, "latent dimension n")->check(IntegerIn(1, 256))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "random seed")->capture_default_str();
  cmd->add_option("--threads", o->threads, "libtorch threads")->check(IntegerIn(1, 256))->capture_default_str();
  auto quiet = std::make_shared<bool>(false);
  auto skip_eval = std::make_shared<bool>(false);
  auto calibrate_only = std::make_shared<bool>(false);
  cmd->add_flag("--quiet", *quiet, "No progress on stderr (default: a bar on a terminal, a line "
                                   "per epoch otherwise)");
  cmd->add_flag("--no-eval", *skip_eval, "Skip the test-split evaluation and the check figure "
                                         "(quick experiments; the card then has no eval)");
  cmd->add_flag("--calibrate-only", *calibrate_only,
                "Keep the trained --out model and refit only its card's likelihood calibration on "
                "the validation samples (same --data, --seed and --reid-model as its training)");
  cmd->callback([o, quiet, skip_eval, calibrate_only] {
    if (*calibrate_only) {
      RunRecalibrateDeepEkf(*o);
    } else {
      RunTrainDeepEkf(*o, *quiet, *skip_eval);
    }
  });
}

void AddEvalDeepEkfCommand(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval-deepekf",
      "Compare DeepEKF with the pixel EKF and the geo EKF on the held-out sequences of a tracklet "
      "dataset: association accuracy, mean log-likelihood of the true detection, predicted "
      "centre error at horizons 1, 5 and 10 frames; overall and per condition.");
  cmd->add_option("--model", a->options.model, "DeepEKF MODEL.pt (a path, or a file of models/)")->required();
  cmd->add_option("--data", a->options.data_dir, "tracklet dataset folder")->required();
  cmd->add_option("--reid-model", a->options.reid_model,
                  "Siamese network of the chip embeddings (default: the card's reid_model)");
  cmd->add_option("--json", a->json, "write the table as JSON");
  cmd->add_option("--samples", a->options.samples, "samples drawn")->check(IntegerIn(1, 10000000))
      ->capture_default_str();
  cmd->add_option("--seed", a->options.seed, "sampler seed")->capture_default_str();
  cmd->add_option("--split", a->options.split, "test or validation")->check(CLI::IsMember({"test", "validation"}))
      ->capture_default_str();
  cmd->add_option("--threads", a->options.threads, "libtorch threads")->check(IntegerIn(1, 256))
      ->capture_default_str();
  cmd->callback([a] { RunEvalDeepEkf(*a); });
}

}  // namespace skytrack::app
