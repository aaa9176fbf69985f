#pragma once
// Training of the re-identification networks (`skytrack train reid`), torch-free interface;
// libtorch is inside learn/train.cc only.
//
// Input: with input_norm "frame-grey-world" every chip is first balanced by its frame's colour
// (tracker::BalanceChipToFrame with DATA/frame_colour.csv, learn/market.h), as ChipEmbedder
// does for the tracker.
// Identity-balanced batches: P identities x K chips (an epoch is as many chips as the training
// split holds: the identities in seeded shuffled passes, K chips per identity drawn without
// replacement while it has enough). Learning rate: linear warm-up over the first epoch, x0.1 for
// the last 30 % of the epochs.
// Loss: batch-hard triplet (Hermans et al. 2017: hardest positive and hardest negative per anchor,
// Euclidean distance, margin) on the embedding plus identity cross-entropy through a BNNeck and a
// linear classifier. Adam. Augmentation on the 8-bit chip (CutChipPixels): background swap (p 0.5
// for a chip with a mask in DATA/masks/: the pixels outside the target become a random ground
// of a random colour and blurred noise texture, so no identity can be told by the ground its
// scenes were shot on), horizontal flip
// (p 0.5), random crop (85-100 % of each side, resized back by the chip cutter), lighting
// (brightness 0.6-1.4 times a per-channel tint 0.92-1.08), Gaussian blur (p 0.3, sigma 0.5-1.5),
// a farther target (p 0.2: down to 12-40 px and back up).
// Determinism: torch::manual_seed(seed), a std::mt19937_64 of our own (seeded from seed) for the
// sampler and the augmentation, explicit thread count: the same seed, threads and BLAS give the
// same weights.
// A validation split of the training identities (never the test split) is held out of training:
// its chips calibrate distances (learn/calibration.h).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace skytrack::learn {

struct TrainOptions {
  std::string arch = "plain";   // "plain" or "attention"
  std::string data_dir;         // Market-1501 layout (bounding_box_train/ is used)
  std::string out_path;         // MODEL.pt, rewritten after each epoch
  int epochs = 30;              // [1, 10000]
  int max_steps = 0;            // > 0: stop after this many steps in all (tests)
  uint64_t seed = 1;
  int threads = 1;              // [1, 256]
  int p = 16, k = 4;            // identities x chips per batch; p >= 2, k >= 2
  double learning_rate = 3.5e-4;
  double weight_decay = 5e-4;   // Adam's L2 term, [0, 1)
  // "step": x0.1 for the last 30 % of the epochs; "cosine": from learning_rate down to 1 % of it
  // over all steps. Both warm up linearly over the first epoch.
  std::string lr_schedule = "step";
  double margin = 0.3;
  double validation_fraction = 0.1;  // of the training identities, [0, 0.5]
  int embedding_dim = 128;
  int heads = 4;
  int input_px = 64;            // the chip's side inside the network (ReidNetConfig::input_px)
  double downscale_fraction = 0.2;  // share of training chips shrunk to 12-40 px and back, [0, 1]
  // Lighting augmentation: each chip's brightness times a factor drawn in [min, max].
  double brightness_min = 0.6, brightness_max = 1.4;
  std::string input_norm = "fixed";  // ReidNetConfig::input_norm
  int base_channels = 32;       // ReidNetConfig::base_channels, [8, 128]
  int extra_blocks = 0;         // ReidNetConfig::extra_blocks, [0, 4]
  double label_smoothing = 0;   // of the identity cross-entropy, [0, 0.5)
  double random_erasing = 0;    // share of training chips with a random rectangle erased, [0, 1]
  bool camera_balanced = false; // an identity's K chips of a batch from as many cameras as it has
  bool IsValid(std::string* error) const;
};

// The shuffled chip indices of one identity reordered round-robin over their cameras (each
// camera in the order it first appears, its chips in their shuffled order): the first K of them
// come from min(K, cameras) different cameras (--camera-balanced). camera_of: each chip's camera.
std::vector<size_t> RoundRobinOverCameras(const std::vector<size_t>& shuffled, const std::vector<int>& camera_of);

struct TrainProgress {
  int epoch = 0, epochs = 0, step = 0, steps_per_epoch = 0;
  double loss = 0, elapsed_s = 0, remaining_s = 0;
};

struct LabelledImage {
  std::string path;
  int identity = 0, camera = 0;
};

struct TrainResult {
  std::vector<double> step_loss;       // every step
  std::vector<double> epoch_loss;      // mean per epoch
  int steps = 0, training_identities = 0, training_chips = 0;
  int training_masks = 0;              // chips with a mask (DATA/masks/), eligible for the swap
  double seconds = 0, chips_per_s = 0;
  std::vector<LabelledImage> validation;  // held-out chips of the validation identities
  std::string blas;                    // torch's BLAS / build summary line
};

// Trains and writes options.out_path (after every epoch and at the end). Throws InputError for
// bad options or data (naming the folder or file).
TrainResult TrainReid(const TrainOptions& options,
                      const std::function<void(const TrainProgress&)>& progress = {});

}  // namespace skytrack::learn
