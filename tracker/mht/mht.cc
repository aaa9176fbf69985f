#include "tracker/mht/mht.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>
#include <vector>

#include "tracker/counters.h"
#include "tracker/hypothesiser.h"
#include "tracker/mht/mwis.h"

namespace skytrack::tracker::mht {

namespace {

// Longest decision window: n_scan + 1 frames.
constexpr int kMaxWindow = 16;
constexpr int32_t kMiss = -1;    // the leaf missed on that frame
constexpr int32_t kAbsent = -2;  // the tree did not exist yet on that frame

}  // namespace

const OptionTable<MhtOptions>& MhtOptionTable() {
  using O = MhtOptions;
  static const auto t = OptionTable<O>()
      .Int("n_scan", &O::n_scan, OptionRange::Closed(0, kMaxWindow - 1),
           "N-scan pruning depth in frames (decisions are fixed N frames back)")
      .Int("max_leaves_per_tree", &O::max_leaves_per_tree, OptionRange::Closed(1, 10000),
           "leaves kept per track tree after branching")
      .Real("prune_llr", &O::prune_llr, OptionRange::Closed(0, 1e6),
            "a tree also drops children scoring more than this below its best child (0: off); "
            "the children of its leaf in the last global hypothesis are kept")
      .Int("prune_above_leaves", &O::prune_above_leaves, OptionRange::Closed(0, 100000000),
           "prune_llr applies on the frames after one with more leaves than this (0: every frame)")
      .Real("prune_release_fraction", &O::prune_release_fraction, OptionRange::Closed(0, 1),
            "once on, pruning stays on while the leaves exceed this fraction of "
            "prune_above_leaves (1: only after a frame above it)")
      .Real("crowd_gate_probability", &O::crowd_gate_probability, OptionRange::LeftOpen(0, 1),
            "on the frames pruning applies every gating comparator gates at no more than this "
            "probability (1: off, their own gates)")
      .Real("detection_probability", &O::detection_probability, OptionRange::Open(0, 1),
            "P_D, probability that a target is detected in a frame")
      .Bool("field_of_view_pd", &O::field_of_view_pd,
            "P_D times the share of a leaf's predicted box inside the image (a track that has "
            "left the view neither pays for misses nor takes clutter at the edge)")
      .Real("min_detection_probability", &O::min_detection_probability,
            OptionRange::Open(0, 1), "floor of that P_D (at most detection_probability)")
      .Real("detection_half_area_px2", &O::detection_half_area_px2, OptionRange::Closed(0, 1e8),
            "P_D also times A / (A + this), A the leaf's predicted box area inside the image in "
            "px^2: small targets are missed more often (0: off)")
      .Real("detection_rate_prior_frames", &O::detection_rate_prior_frames,
            OptionRange::Closed(0, 1e6),
            "P_D learnt per hypothesis from its own detections and frames in view, with a prior "
            "of this many frames at the P_D above (capped at detection_probability; 0: off)")
      .Real("log_new_target_vs_clutter", &O::log_new_target_vs_clutter, OptionRange::Any(),
            "log(beta_NT / beta_FT): score of a new tree")
      .Real("confirm_score", &O::confirm_score, OptionRange::Any(),
            "score a tree's selected leaf needs to be confirmed")
      .Int("confirm_hits", &O::confirm_hits, OptionRange::Closed(1, 1000),
           "detections a tree's selected leaf needs to be confirmed")
      .Int("max_consecutive_misses", &O::max_consecutive_misses, OptionRange::Closed(0, 1000),
           "misses after which a leaf's track ends")
      .Real("tentative_delete_score", &O::tentative_delete_score, OptionRange::Any(),
            "a never-confirmed tree is deleted below this best score")
      .Int64("solver_node_budget", &O::solver_node_budget, OptionRange::Closed(1, 1e12),
             "branch-and-bound nodes per frame for the exact global hypothesis (deterministic)")
      .Real("solver_budget_ms", &O::solver_budget_ms, OptionRange::Closed(0, 1e9),
            "opt-in wall-clock safety net per frame, milliseconds (0: none; outputs then depend "
            "on machine speed)")
      .Int("exact_cluster_leaves", &O::exact_cluster_leaves, OptionRange::Closed(2, 1000000),
           "clusters with more positive leaves skip the exact search: greedy + local search")
      .Int("local_window_trees", &O::local_window_trees, OptionRange::Closed(2, 64),
           "trees re-solved together in one window of the local search")
      .Int64("local_window_nodes", &O::local_window_nodes, OptionRange::Closed(1, 1e9),
             "branch-and-bound nodes per local-search window")
      .Bool("output_missed_frames", &O::output_missed_frames,
            "also output boxes on frames the best path missed between two of its detections "
            "(confidence 0)")
      .Int("max_bridged_misses", &O::max_bridged_misses, OptionRange::Closed(0, 1000),
           "longest gap (frames) whose boxes are output")
      .Bool("bridge_to_next_detection", &O::bridge_to_next_detection,
            "those boxes: the comparator's prediction moved linearly to meet the detection "
            "after the gap (true) or the prediction alone (false)");
  return t;
}

bool MhtOptions::IsValid(std::string* error) const {
  if (!MhtOptionTable().Check(*this, error)) return false;
  // The one rule between options.
  if (!(min_detection_probability <= detection_probability)) {
    if (error) {
      *error = "min_detection_probability, detection_probability: " +
               FormatOptionValue(min_detection_probability) + ", " +
               FormatOptionValue(detection_probability) +
               ": min_detection_probability must be <= detection_probability";
    }
    return false;
  }
  return true;
}

namespace {

// A track hypothesis: the leaf of a track tree. Its path inside the decision window is det[]
// (indexed by ring slot = step % window); older frames are fixed in the tree's committed path.
struct Leaf {
  std::unique_ptr<SignatureState> state;
  double score = 0;
  int tree = 0;             // index into trees_
  int hits = 0;             // detections on the whole path (root included)
  int misses_run = 0;       // consecutive misses at the end of the path
  // Frames since the tree's first detection, each weighted by its predicted box's share inside
  // the image (detection_rate_prior_frames).
  float frames_in_view = 0;
  bool selected = false;    // in the current best global hypothesis
  // The track ended here (it ran out of misses): no more detections, the score is kept.
  bool terminated = false;
  std::array<int32_t, kMaxWindow> det;
  // Only when output_missed_frames: the comparator's predicted box at each frame of the window
  // that the path missed, and at a detection that ended a run of misses (where the gap is
  // bridged to); {0, 0, -1, -1} where there is none.
  std::array<std::array<float, 4>, kMaxWindow> miss_box{};
};

struct Tree {
  int id = 0;
  bool ever_confirmed = false;
  bool alive = true;
  double best_score = 0;
  int leaf_begin = 0, leaf_end = 0;  // its leaves in leaves_
  // Frames already decided (older than the window). Miss rows are kept only when
  // output_missed_frames; trailing misses are dropped at output (RetireTree).
  std::vector<TrackBox> committed;
  std::vector<char> committed_miss;  // kMissNone, kMissPredicted or kMissNoBox per row
  std::vector<std::array<float, 4>> committed_pred;  // per row: the leaf's miss_box there
};

// committed_miss values: a row made from a detection, a missed frame with the comparator's
// predicted box, a missed frame without one (kept only for interpolation).
constexpr char kMissNone = 0;
constexpr char kMissPredicted = 1;
constexpr char kMissNoBox = 2;
constexpr std::array<float, 4> kNoBox = {0, 0, -1, -1};

std::array<float, 4> ToArray(const BoundingBox& b) {
  return {static_cast<float>(b.x_px), static_cast<float>(b.y_px), static_cast<float>(b.w_px),
          static_cast<float>(b.h_px)};
}
BoundingBox FromArray(const std::array<float, 4>& a) { return {a[0], a[1], a[2], a[3]}; }

// A branch before it becomes a leaf: parent leaf, detection (or kMiss), score; `terminal`:
// the track-termination branch (det is kMiss).
struct Candidate {
  int parent;
  int32_t det;
  double score;
  bool terminal = false;
  float view_share = 1;  // the parent's predicted box's share inside the image
};

class MhtAssociator final : public Associator {
 public:
  MhtAssociator(const MhtOptions& options, std::unique_ptr<SignatureComparator> scorer)
      : opt_(options), scorer_(CheckScorer(std::move(scorer))), hypothesiser_(scorer_.get()) {
    std::string error;
    if (!opt_.IsValid(&error)) throw std::invalid_argument("MhtOptions: " + error);
    window_ = opt_.n_scan + 1;
    log_pd_ = std::log(opt_.detection_probability);
    log_miss_ = std::log1p(-opt_.detection_probability);
    ring_.resize(window_);
  }

  std::string name() const override { return "mht-" + scorer_->name(); }
  void ProcessFrame(const FrameInput& frame) override;
  std::vector<TrackBox> Finish() override;
  std::vector<TrackBox> ConfirmedTracks() const override;
  std::map<std::string, double> Stats() const override;

 private:
  struct FrameRecord {
    int step = -1;
    int frame = 0;
    std::vector<Detection> dets;
    int key_offset = 0;  // first key id of this frame's detections in the current window
  };

  // One frame's branching (Branch): the leaves' gated detections, each tree's candidate
  // branches, the end of a tree whose leaves all ended, pruning to max_leaves_per_tree, the
  // kept candidates made leaves.
  void Branch(const FrameInput& frame, int slot);
  void HypothesiseLeaves(const FrameInput& frame);
  bool CollectCandidates(const Tree& tree, const FrameContext& ctx, int* state_index,
                         size_t* next_pair);
  void EndTree(Tree& tree, int old_begin, int old_end);
  void PruneCandidates();
  void GrowLeaves(const FrameInput& frame, int slot);
  Leaf DetectionChild(const Candidate& c, const FrameInput& frame, int slot);
  Leaf MissChild(const Candidate& c, const FrameContext& ctx, int slot);
  void StartTrees(const FrameInput& frame, int slot);
  void UpdateTreeStatus();
  void Compact();
  // The global hypothesis (SolveGlobalHypothesis): key ids of the window's detections, the
  // conflict graph's clusters, each cluster solved and its selection applied, confirmation.
  void SolveGlobalHypothesis();
  int NumberWindowKeys();
  int BuildClusters(int num_keys);
  void SolveClusters(int num_keys, std::chrono::steady_clock::time_point deadline);
  void SelectBestLeaf(const Tree& tree);
  void BuildClusterProblem(int tb, int te, std::vector<int>* local_key,
                           std::vector<int>* touched_keys);
  void ConfirmSelectedTrees();
  void Commit(int step);
  void RetireTree(Tree& tree);
  int KeyOf(int slot, int32_t det) const { return ring_[slot].key_offset + det; }

  static std::unique_ptr<SignatureComparator> CheckScorer(std::unique_ptr<SignatureComparator> s) {
    if (!s) throw std::invalid_argument("MakeMhtAssociator: the comparator is null");
    return s;
  }

  MhtOptions opt_;
  std::unique_ptr<SignatureComparator> scorer_;
  Hypothesiser hypothesiser_;  // predict / gate / score, on scorer_
  int window_ = 1;
  double log_pd_ = 0, log_miss_ = 0;
  void LeafDetectionProbability(const Leaf& leaf, const FrameContext& ctx, double* log_pd,
                                double* log_miss, float* view_share) const;
  int step_ = -1;           // index of the last processed frame (0-based)
  int next_tree_id_ = 1;
  std::vector<FrameRecord> ring_;
  std::vector<Tree> trees_;
  std::vector<Leaf> leaves_, next_leaves_;
  std::vector<TrackBox> finished_;  // output rows of trees retired so far
  bool finished_called_ = false;

  // Scratch (kept between frames to avoid reallocation).
  std::vector<Candidate> candidates_;
  std::vector<int> order_;
  std::vector<int> uf_parent_, key_first_tree_, cluster_of_tree_, cluster_ids_, cluster_begin_;
  std::vector<int> tree_order_;
  std::vector<char> claimed_;
  mht::MwisProblem problem_;
  mht::MwisSolver solver_;
  mht::MwisResult result_;
  std::vector<int> item_leaf_, item_keys_;
  std::vector<SignatureState*> step_states_;  // the frame's live leaves' states
  std::vector<GatedPair> gated_;               // their gated detections

  bool prune_now_ = false;  // score-ratio pruning on this frame (Branch)

  // Statistics.
  long frames_ = 0, trees_created_ = 0, trees_confirmed_ = 0, pruned_frames_ = 0;
  double leaves_sum_ = 0, leaves_max_ = 0, clusters_sum_ = 0, clusters_max_ = 0;
  double cluster_leaves_max_ = 0;
  int64_t solver_nodes_ = 0;
  long mwis_exact_ = 0, mwis_fallbacks_ = 0, mwis_local_ = 0, mwis_local_improved_ = 0;
  double solver_time_total_ms_ = 0, solver_time_max_ms_ = 0;
};

// Union-find with path halving over tree indices.
int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

void MhtAssociator::ProcessFrame(const FrameInput& frame) {
  if (finished_called_) throw std::logic_error("MhtAssociator: ProcessFrame after Finish");
  ++step_;
  ++frames_;
  const int slot = step_ % window_;
  // The slot's previous frame (step_ - window_) was committed on the previous step.
  FrameRecord& rec = ring_[slot];
  rec.step = step_;
  rec.frame = frame.context.frame;
  rec.dets.clear();
  for (const Observation& o : frame.observations) rec.dets.push_back(o.detection);

  Branch(frame, slot);
  StartTrees(frame, slot);
  UpdateTreeStatus();
  Compact();
  SolveGlobalHypothesis();
  if (step_ - opt_.n_scan >= 0) Commit(step_ - opt_.n_scan);
  Compact();

  const double n_leaves = static_cast<double>(leaves_.size());
  leaves_sum_ += n_leaves;
  leaves_max_ = std::max(leaves_max_, n_leaves);
}

// log P_D and log(1 - P_D) of a predicted leaf (MhtOptions::field_of_view_pd,
// detection_half_area_px2, detection_rate_prior_frames), and its predicted box's share inside the
// image; left as they are when none applies: the predicted box wholly inside the image (or no
// image size), no size term and no learnt rate, or no box.
void MhtAssociator::LeafDetectionProbability(const Leaf& leaf, const FrameContext& ctx,
                                             double* log_pd, double* log_miss,
                                             float* view_share) const {
  *view_share = 1;
  const bool by_area = opt_.detection_half_area_px2 > 0;
  const bool by_rate = opt_.detection_rate_prior_frames > 0;
  if (!opt_.field_of_view_pd && !by_area && !by_rate) return;
  BoundingBox b;
  if (!scorer_->PredictedBox(*leaf.state, &b) || !(b.w_px > 0 && b.h_px > 0)) return;
  double inside = 1.0, area = b.w_px * b.h_px;
  if (opt_.field_of_view_pd && ctx.image_width_px > 0 && ctx.image_height_px > 0) {
    const double iw = std::max(0.0, std::min(b.x_px + b.w_px, double(ctx.image_width_px)) - std::max(b.x_px, 0.0));
    const double ih = std::max(0.0, std::min(b.y_px + b.h_px, double(ctx.image_height_px)) - std::max(b.y_px, 0.0));
    const double share = iw * ih / (b.w_px * b.h_px);
    if (share < 1.0) {  // partly outside (NaN: leave P_D)
      inside = share;
      area = iw * ih;
      *view_share = static_cast<float>(share);
    }
  }
  double pd;
  if (by_rate) {
    double prior = opt_.detection_probability;
    if (by_area) prior *= area / (area + opt_.detection_half_area_px2);
    const double k = opt_.detection_rate_prior_frames;
    const double rate = (double(leaf.hits - 1) + k * prior) / (double(leaf.frames_in_view) + k);
    pd = std::min(opt_.detection_probability, rate) * inside;
  } else {
    double factor = inside;
    if (by_area) factor *= area / (area + opt_.detection_half_area_px2);
    if (!(factor < 1.0)) return;
    pd = opt_.detection_probability * factor;
  }
  pd = std::max(opt_.min_detection_probability, pd);
  *log_pd = std::log(pd);
  *log_miss = std::log1p(-pd);
}

// Predict every leaf once, score it against every detection, keep the best children per tree.
// Child score (Blackman 2004 eq. 9; Kim and Rehg 2015 eq. 2): parent + log P_D + llr for a
// detection in the gate, parent + log(1 - P_D) for the missed-detection branch.
void MhtAssociator::Branch(const FrameInput& frame, int slot) {
  next_leaves_.clear();
  // Score-ratio pruning this frame: when on, and the last frame's leaves exceeded the threshold.
  // On after a frame above prune_above_leaves; once on, on while the leaves stay above
  // prune_release_fraction of it (a crowd pruned to just under the threshold is not let
  // unpruned, and with its own gates, into the next frame).
  const double n = static_cast<double>(leaves_.size()), above = double(opt_.prune_above_leaves);
  prune_now_ = opt_.prune_llr > 0 && (n > above || (prune_now_ && n > opt_.prune_release_fraction * above));
  if (prune_now_) ++pruned_frames_;
  HypothesiseLeaves(frame);
  int state_index = 0;
  size_t next_pair = 0;
  for (Tree& tree : trees_) {
    const bool all_terminated = CollectCandidates(tree, frame.context, &state_index, &next_pair);
    const int old_begin = tree.leaf_begin, old_end = tree.leaf_end;
    const int first = static_cast<int>(next_leaves_.size());
    tree.leaf_begin = tree.leaf_end = first;
    if (candidates_.empty() || all_terminated) {
      EndTree(tree, old_begin, old_end);
      continue;
    }
    PruneCandidates();
    GrowLeaves(frame, slot);
    tree.leaf_end = static_cast<int>(next_leaves_.size());
  }
  std::swap(leaves_, next_leaves_);
  next_leaves_.clear();
}

// Predict, gate and score every leaf that has not ended (the shared step, hypothesiser.h), in
// tree and leaf order; the gated pairs come back in gated_, grouped by leaf in that order.
void MhtAssociator::HypothesiseLeaves(const FrameInput& frame) {
  step_states_.clear();
  for (const Tree& tree : trees_) {
    for (int l = tree.leaf_begin; l < tree.leaf_end; ++l) {
      if (!leaves_[l].terminated) step_states_.push_back(leaves_[l].state.get());
    }
  }
  hypothesiser_.Hypothesise(frame, step_states_, &gated_, prune_now_ ? opt_.crowd_gate_probability : 1.0);
}

// The branches of `tree`'s leaves into candidates_: each live leaf's gated detections (from
// gated_ at *next_pair, the leaf being live state *state_index) and its miss or its track's end;
// an ended leaf carries on. Whether every leaf of the tree had ended.
bool MhtAssociator::CollectCandidates(const Tree& tree, const FrameContext& ctx, int* state_index,
                                      size_t* next_pair) {
  candidates_.clear();
  bool all_terminated = true;
  for (int l = tree.leaf_begin; l < tree.leaf_end; ++l) {
    Leaf& leaf = leaves_[l];
    if (leaf.terminated) {
      // An ended track carries on unchanged until N-scan pruning decides it.
      candidates_.push_back({l, kMiss, leaf.score, true});
      continue;
    }
    all_terminated = false;
    double log_pd = log_pd_, log_miss = log_miss_;
    float share = 1;
    LeafDetectionProbability(leaf, ctx, &log_pd, &log_miss, &share);
    for (; *next_pair < gated_.size() && gated_[*next_pair].state == *state_index; ++*next_pair) {
      const GatedPair& g = gated_[*next_pair];
      candidates_.push_back({l, g.observation, leaf.score + log_pd + g.score.llr(), false, share});
    }
    ++*state_index;
    if (leaf.misses_run + 1 <= opt_.max_consecutive_misses) {
      candidates_.push_back({l, kMiss, leaf.score + log_miss, false, share});
    } else {
      // Out of misses: the track ends and keeps its score (track termination as a
      // hypothesis, Blackman 2004). Without it the tree's whole score would vanish from the
      // global hypothesis, and the solver would rather hand it another tree's detection.
      candidates_.push_back({l, kMiss, leaf.score, true});
    }
  }
  return all_terminated;
}

// Every leaf ended (ran past max_consecutive_misses): the tree ends. Its best leaf (among the
// old leaves [old_begin, old_end)) keeps its detections still in the window (only when
// max_consecutive_misses < n_scan) for output.
void MhtAssociator::EndTree(Tree& tree, int old_begin, int old_end) {
  int best = old_begin;
  for (int l = old_begin; l < old_end; ++l) {
    if (leaves_[l].score > leaves_[best].score) best = l;
  }
  for (int s = std::max(0, step_ - opt_.n_scan); s < step_; ++s) {
    const int32_t d = leaves_[best].det[s % window_];
    const FrameRecord& r = ring_[s % window_];
    if (d >= 0) {
      tree.committed.push_back({r.frame, tree.id, r.dets[d].box, r.dets[d].score, r.dets[d].class_id});
      tree.committed_miss.push_back(kMissNone);
      tree.committed_pred.push_back(kNoBox);
    }
  }
  tree.alive = false;
}

// Keep every child of the tree's leaf in the last global hypothesis, then the best others up
// to max_leaves_per_tree (ties: parent, then detection, for determinism); candidates_ ends
// sorted best first. The children of the selected leaf extend the last global hypothesis;
// without them, a tree whose own detection is missing keeps only branches that took a
// neighbour's detection (a few points better locally than its miss branch) and the global
// hypothesis is forced into a swap.
void MhtAssociator::PruneCandidates() {
  const auto better = [](const Candidate& a, const Candidate& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.parent != b.parent) return a.parent < b.parent;
    return a.det < b.det;
  };
  const auto protected_end =
      std::stable_partition(candidates_.begin(), candidates_.end(),
                            [&](const Candidate& c) { return leaves_[c.parent].selected; });
  const size_t n_protected = static_cast<size_t>(protected_end - candidates_.begin());
  if (prune_now_ && !candidates_.empty()) {
    // Score-ratio pruning of the unprotected children against the tree's best child.
    double best = -std::numeric_limits<double>::infinity();
    for (const Candidate& c : candidates_) best = std::max(best, c.score);
    const double floor = best - opt_.prune_llr;
    const auto kept_end = std::stable_partition(
        protected_end, candidates_.end(), [floor](const Candidate& c) { return c.score >= floor; });
    candidates_.erase(kept_end, candidates_.end());
  }
  const size_t keep =
      std::max(n_protected, std::min<size_t>(candidates_.size(), opt_.max_leaves_per_tree));
  if (keep < candidates_.size()) {
    std::nth_element(candidates_.begin() + n_protected, candidates_.begin() + keep,
                     candidates_.end(), better);
    candidates_.resize(keep);
  }
  std::sort(candidates_.begin(), candidates_.end(), better);
}

// The kept candidates become leaves in next_leaves_: detection children first (they read the
// parent state), then misses (they take it over).
void MhtAssociator::GrowLeaves(const FrameInput& frame, int slot) {
  for (const Candidate& c : candidates_) {
    if (c.det != kMiss) next_leaves_.push_back(DetectionChild(c, frame, slot));
  }
  for (const Candidate& c : candidates_) {
    if (c.det == kMiss) next_leaves_.push_back(MissChild(c, frame.context, slot));
  }
}

// The leaf of candidate `c` that takes its detection: the parent state updated with it.
Leaf MhtAssociator::DetectionChild(const Candidate& c, const FrameInput& frame, int slot) {
  const FrameContext& ctx = frame.context;
  const Leaf& parent = leaves_[c.parent];
  Leaf child;
  child.state = scorer_->Update(*parent.state, frame.observations[c.det], ctx);
  child.score = c.score;
  child.tree = parent.tree;
  child.hits = parent.hits + 1;
  child.misses_run = 0;
  child.frames_in_view = parent.frames_in_view + c.view_share;
  child.det = parent.det;
  child.miss_box = parent.miss_box;
  child.det[slot] = c.det;
  if (opt_.output_missed_frames) {
    // Where a run of misses ends, the open-loop prediction here (the parent state is
    // predicted to this frame; Update left it as it was) is what the gap is bridged to.
    child.miss_box[slot] = kNoBox;
    BoundingBox b;
    if (parent.misses_run > 0 && opt_.bridge_to_next_detection &&
        scorer_->OutputBox(*parent.state, &b)) {
      child.miss_box[slot] = ToArray(b);
    }
  }
  return child;
}

// The leaf of miss candidate `c` (a missed detection, or the track's end when c.terminal): it
// takes the parent state over.
Leaf MhtAssociator::MissChild(const Candidate& c, const FrameContext& ctx, int slot) {
  Leaf& parent = leaves_[c.parent];
  Leaf child;
  if (c.terminal) {
    child.miss_box[slot] = kNoBox;  // no box after the track ended
  } else {
    scorer_->Miss(*parent.state, ctx);
  }
  if (opt_.output_missed_frames && !c.terminal) {
    BoundingBox b;
    child.miss_box[slot] = scorer_->OutputBox(*parent.state, &b) ? ToArray(b) : kNoBox;
  }
  child.state = std::move(parent.state);
  child.score = c.score;
  child.tree = parent.tree;
  child.hits = parent.hits;
  child.misses_run = parent.misses_run + 1;
  child.frames_in_view = parent.frames_in_view + (c.terminal ? 0.0f : c.view_share);
  child.terminated = c.terminal;
  child.det = parent.det;
  const auto mb = child.miss_box[slot];
  child.miss_box = parent.miss_box;
  child.miss_box[slot] = mb;
  child.det[slot] = kMiss;
  return child;
}

// One new tree per detection (Kim and Rehg 2015 sec. 2.1), scored log(beta_NT / beta_FT).
void MhtAssociator::StartTrees(const FrameInput& frame, int slot) {
  for (size_t j = 0; j < frame.observations.size(); ++j) {
    Tree tree;
    tree.id = next_tree_id_++;
    tree.leaf_begin = static_cast<int>(leaves_.size());
    Leaf leaf;
    leaf.state = scorer_->Initiate(frame.observations[j], frame.context);
    leaf.score = opt_.log_new_target_vs_clutter;
    leaf.tree = static_cast<int>(trees_.size());
    leaf.hits = 1;
    leaf.det.fill(kAbsent);
    leaf.det[slot] = static_cast<int32_t>(j);
    leaves_.push_back(std::move(leaf));
    tree.leaf_end = static_cast<int>(leaves_.size());
    trees_.push_back(std::move(tree));
    ++trees_created_;
  }
}

// Best score per tree; deletion of tentative trees that fell below the threshold.
void MhtAssociator::UpdateTreeStatus() {
  for (Tree& tree : trees_) {
    if (!tree.alive) continue;
    double best = -std::numeric_limits<double>::infinity();
    for (int l = tree.leaf_begin; l < tree.leaf_end; ++l) best = std::max(best, leaves_[l].score);
    tree.best_score = best;
    if (!tree.ever_confirmed && best < opt_.tentative_delete_score) tree.alive = false;
  }
}

// Output rows of a tree that leaves the forest (only trees that were ever confirmed): its
// committed path without trailing misses.
void MhtAssociator::RetireTree(Tree& tree) {
  if (!tree.ever_confirmed) return;
  size_t end = tree.committed.size();
  while (end > 0 && tree.committed_miss[end - 1] != kMissNone) --end;
  size_t prev = 0;  // the last row made from a detection (the root is one)
  for (size_t i = 0; i < end; ++i) {
    const char kind = tree.committed_miss[i];
    if (kind == kMissNone) {
      finished_.push_back(tree.committed[i]);
      prev = i;
      continue;
    }
    // A miss between the detections a and b either side (both exist: the root is a detection
    // and trailing misses were cut above).
    size_t next = i + 1;
    while (tree.committed_miss[next] != kMissNone) ++next;
    const TrackBox& a = tree.committed[prev];
    const TrackBox& b = tree.committed[next];
    if (b.frame - a.frame - 1 > opt_.max_bridged_misses) continue;
    if (!opt_.bridge_to_next_detection) {
      if (kind == kMissPredicted) finished_.push_back(tree.committed[i]);
      continue;
    }
    // u runs from 0 at a to 1 at b.
    const double u = static_cast<double>(tree.committed[i].frame - a.frame) /
                     static_cast<double>(b.frame - a.frame);
    const std::array<float, 4>& pred_b = tree.committed_pred[next];
    TrackBox row = tree.committed[i];
    if (kind == kMissPredicted && pred_b[2] >= 0) {
      // The prediction, moved linearly so that it meets b: it keeps what the comparator knows
      // of the frames between (camera motion through the metadata) and ends where b was seen.
      row.box.x_px += u * (b.box.x_px - pred_b[0]);
      row.box.y_px += u * (b.box.y_px - pred_b[1]);
      row.box.w_px += u * (b.box.w_px - pred_b[2]);
      row.box.h_px += u * (b.box.h_px - pred_b[3]);
    } else if (kind != kMissPredicted) {
      // No prediction: linear in frame between a and b.
      row.box.x_px = a.box.x_px + u * (b.box.x_px - a.box.x_px);
      row.box.y_px = a.box.y_px + u * (b.box.y_px - a.box.y_px);
      row.box.w_px = a.box.w_px + u * (b.box.w_px - a.box.w_px);
      row.box.h_px = a.box.h_px + u * (b.box.h_px - a.box.h_px);
    }
    if (row.box.w_px > 0 && row.box.h_px > 0) finished_.push_back(row);
  }
}

// Removes dead trees and the leaves of dead trees or leaves marked by score = NaN, keeping
// the grouping of leaves by tree.
void MhtAssociator::Compact() {
  size_t t_out = 0;
  size_t l_out = 0;
  for (size_t t = 0; t < trees_.size(); ++t) {
    Tree& tree = trees_[t];
    int begin = static_cast<int>(l_out);
    if (tree.alive) {
      for (int l = tree.leaf_begin; l < tree.leaf_end; ++l) {
        if (std::isnan(leaves_[l].score)) continue;
        leaves_[l].tree = static_cast<int>(t_out);
        if (static_cast<size_t>(l) != l_out) leaves_[l_out] = std::move(leaves_[l]);
        ++l_out;
      }
      if (static_cast<int>(l_out) == begin) tree.alive = false;
    }
    if (!tree.alive) {
      RetireTree(tree);
      l_out = begin;
      continue;
    }
    tree.leaf_begin = begin;
    tree.leaf_end = static_cast<int>(l_out);
    if (t != t_out) trees_[t_out] = std::move(tree);
    ++t_out;
  }
  trees_.resize(t_out);
  // Leaves past l_out hold moved-from or dead states; release them.
  while (leaves_.size() > l_out) leaves_.pop_back();
}

// Best global hypothesis: MWIS of the positive-score leaves (see mht.h), per cluster.
void MhtAssociator::SolveGlobalHypothesis() {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  // No wall-clock limit unless asked for (MhtOptions::solver_budget_ms): outputs depend only on
  // the deterministic node budget.
  const auto deadline =
      opt_.solver_budget_ms > 0
          ? start + std::chrono::duration_cast<Clock::duration>(
                        std::chrono::duration<double, std::milli>(opt_.solver_budget_ms))
          : Clock::time_point::max();
  const int num_keys = NumberWindowKeys();
  for (Leaf& leaf : leaves_) leaf.selected = false;
  const int n_clusters = BuildClusters(num_keys);
  SolveClusters(num_keys, deadline);
  ConfirmSelectedTrees();
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  solver_time_total_ms_ += ms;
  solver_time_max_ms_ = std::max(solver_time_max_ms_, ms);
  clusters_sum_ += n_clusters;
  clusters_max_ = std::max(clusters_max_, static_cast<double>(n_clusters));

}

// Key ids for every detection of the window (FrameRecord::key_offset, KeyOf); their number.
int MhtAssociator::NumberWindowKeys() {
  int num_keys = 0;
  for (int s = 0; s < window_; ++s) {
    ring_[s].key_offset = num_keys;
    if (ring_[s].step >= 0 && ring_[s].step > step_ - window_) {
      num_keys += static_cast<int>(ring_[s].dets.size());
    }
  }
  return num_keys;
}

// The conflict graph's connected components: trees whose positive leaves share a detection of
// the window are one cluster. Numbers the clusters that have a positive leaf in order of their
// first such leaf (cluster_of_tree_), counts their positive leaves (cluster_ids_), lists the
// trees of cluster c at tree_order_[cluster_begin_[c], cluster_begin_[c + 1]) in tree order and
// the clusters smallest first in order_. Returns the number of clusters.
int MhtAssociator::BuildClusters(int num_keys) {
  const int n_trees = static_cast<int>(trees_.size());
  // Clusters: union the trees whose positive leaves share a detection.
  uf_parent_.resize(n_trees);
  std::iota(uf_parent_.begin(), uf_parent_.end(), 0);
  key_first_tree_.assign(num_keys, -1);
  for (const Leaf& leaf : leaves_) {
    if (!(leaf.score > 0)) continue;
    for (int s = 0; s < window_; ++s) {
      if (leaf.det[s] < 0) continue;
      int& first = key_first_tree_[KeyOf(s, leaf.det[s])];
      if (first < 0) {
        first = leaf.tree;
      } else {
        const int a = Find(uf_parent_, first), b = Find(uf_parent_, leaf.tree);
        if (a != b) uf_parent_[std::max(a, b)] = std::min(a, b);
      }
    }
  }
  // Number the clusters that have a positive leaf; count their leaves.
  cluster_of_tree_.assign(n_trees, -1);
  std::vector<int>& cluster_size = cluster_ids_;
  cluster_size.clear();
  std::vector<int> root_cluster(n_trees, -1);
  for (const Leaf& leaf : leaves_) {
    if (!(leaf.score > 0)) continue;
    const int r = Find(uf_parent_, leaf.tree);
    if (root_cluster[r] < 0) {
      root_cluster[r] = static_cast<int>(cluster_size.size());
      cluster_size.push_back(0);
    }
    cluster_of_tree_[leaf.tree] = root_cluster[r];
    ++cluster_size[root_cluster[r]];
  }
  const int n_clusters = static_cast<int>(cluster_size.size());
  // Trees of each cluster, contiguous (counting sort by cluster id keeps tree order).
  std::vector<int>& cluster_begin = cluster_begin_;
  cluster_begin.assign(n_clusters + 1, 0);
  for (int t = 0; t < n_trees; ++t) {
    if (cluster_of_tree_[t] >= 0) ++cluster_begin[cluster_of_tree_[t] + 1];
  }
  for (int c = 0; c < n_clusters; ++c) cluster_begin[c + 1] += cluster_begin[c];
  tree_order_.resize(cluster_begin[n_clusters]);
  {
    std::vector<int> cursor(cluster_begin.begin(), cluster_begin.end() - 1);
    for (int t = 0; t < n_trees; ++t) {
      if (cluster_of_tree_[t] >= 0) tree_order_[cursor[cluster_of_tree_[t]]++] = t;
    }
  }
  // Smallest clusters first, so a tripped budget hits as few as possible.
  order_.resize(n_clusters);
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(), [&](int a, int b) {
    return cluster_size[a] < cluster_size[b] || (cluster_size[a] == cluster_size[b] && a < b);
  });
  return n_clusters;
}

// Selects each cluster's leaves of the global hypothesis (Leaf::selected), in order_: a
// one-tree cluster its best positive leaf, any other the MWIS of its positive leaves, exact
// within the frame's node budget and `deadline`, else greedy + 1-swap (counted).
void MhtAssociator::SolveClusters(int num_keys,
                                  std::chrono::steady_clock::time_point deadline) {
  const std::vector<int>& cluster_size = cluster_ids_;
  std::vector<int> local_key(num_keys, -1);
  std::vector<int> touched_keys;
  bool budget_spent = false;
  int64_t nodes_left = opt_.solver_node_budget;
  for (int c : order_) {
    cluster_leaves_max_ = std::max(cluster_leaves_max_, static_cast<double>(cluster_size[c]));
    const int tb = cluster_begin_[c], te = cluster_begin_[c + 1];
    if (te - tb == 1) {
      SelectBestLeaf(trees_[tree_order_[tb]]);
      ++mwis_exact_;
      continue;
    }
    BuildClusterProblem(tb, te, &local_key, &touched_keys);
    bool solved = false;
    if (cluster_size[c] <= opt_.exact_cluster_leaves && !budget_spent &&
        std::chrono::steady_clock::now() < deadline && nodes_left > 0) {
      solver_.set_node_limit(nodes_left);
      solver_.Solve(problem_, deadline, &result_);
      nodes_left -= result_.nodes;
      solver_nodes_ += result_.nodes;
      solved = result_.exact;
    }
    if (!solved) {
      // Too large for the exact search, or its budget ran out: greedy + local search.
      MwisSolver::LocalSearchLimits limits;
      limits.window_groups = opt_.local_window_trees;
      limits.window_nodes = opt_.local_window_nodes;
      limits.deadline = deadline;
      solver_.SolveLocal(problem_, limits, &result_);
      solver_nodes_ += result_.nodes;
      ++mwis_local_;
      mwis_local_improved_ += solver_.improved_windows();
    }
    if (solved) {
      ++mwis_exact_;
    } else {
      ++mwis_fallbacks_;
      if (cluster_size[c] <= opt_.exact_cluster_leaves) budget_spent = true;
    }
    for (int i : result_.chosen) leaves_[item_leaf_[i]].selected = true;
  }
}

// One tree: its best positive leaf (leaves of one tree all conflict).
void MhtAssociator::SelectBestLeaf(const Tree& tree) {
  int best = -1;
  for (int l = tree.leaf_begin; l < tree.leaf_end; ++l) {
    if (leaves_[l].score > 0 && (best < 0 || leaves_[l].score > leaves_[best].score)) best = l;
  }
  leaves_[best].selected = true;
}

// The MWIS problem (problem_) of the cluster whose trees are tree_order_[tb, te): an item per
// positive leaf (item_leaf_), its group the tree, its keys the leaf's detections in the window
// numbered locally. `local_key` (all -1 on entry and on return) and `touched_keys` are scratch.
void MhtAssociator::BuildClusterProblem(int tb, int te, std::vector<int>* local_key,
                                        std::vector<int>* touched_keys) {
  problem_.Clear();
  item_leaf_.clear();
  touched_keys->clear();
  for (int q = tb; q < te; ++q) {
    const Tree& tree = trees_[tree_order_[q]];
    for (int l = tree.leaf_begin; l < tree.leaf_end; ++l) {
      const Leaf& leaf = leaves_[l];
      if (!(leaf.score > 0)) continue;
      item_keys_.clear();
      for (int s = 0; s < window_; ++s) {
        if (leaf.det[s] < 0) continue;
        int& lk = (*local_key)[KeyOf(s, leaf.det[s])];
        if (lk < 0) {
          lk = static_cast<int>(touched_keys->size());
          touched_keys->push_back(KeyOf(s, leaf.det[s]));
        }
        item_keys_.push_back(lk);
      }
      problem_.AddItem(leaf.score, q - tb, item_keys_.data(), static_cast<int>(item_keys_.size()));
      item_leaf_.push_back(l);
    }
  }
  for (int k : *touched_keys) (*local_key)[k] = -1;
}

// Confirmation: a tree whose leaf in the global hypothesis has enough score and detections
// (trees outside it, e.g. duplicates started from an explained detection, stay tentative).
void MhtAssociator::ConfirmSelectedTrees() {
  for (const Leaf& leaf : leaves_) {
    if (!leaf.selected) continue;
    Tree& tree = trees_[leaf.tree];
    if (!tree.ever_confirmed && leaf.score >= opt_.confirm_score && leaf.hits >= opt_.confirm_hits) {
      tree.ever_confirmed = true;
      ++trees_confirmed_;
    }
  }
}

// N-scan pruning at `step` (Kim and Rehg 2015 sec. 2.4): fix each tree's decision on that frame.
// Trees of the global hypothesis keep the branches through their selected leaf's node; the
// other trees, best first, keep those through their best leaf whose detection on that frame is
// not already taken; a tree with no such leaf is deleted. Leaves to drop get score = NaN.
void MhtAssociator::Commit(int step) {
  const int slot = step % window_;
  FrameRecord& rec = ring_[slot];
  claimed_.assign(rec.dets.size(), 0);
  const auto keep_through = [&](Tree& tree, int32_t det) {
    for (int l = tree.leaf_begin; l < tree.leaf_end; ++l) {
      if (leaves_[l].det[slot] != det) leaves_[l].score = std::numeric_limits<double>::quiet_NaN();
    }
    // The miss box is the same in every kept leaf (same node); take the first of them (not the
    // tree's first leaf, which may be one being dropped, whose slot holds an older frame's box).
    int kept = tree.leaf_begin;
    while (kept + 1 < tree.leaf_end && leaves_[kept].det[slot] != det) ++kept;
    const std::array<float, 4>& mb = leaves_[kept].miss_box[slot];
    if (det >= 0) {
      claimed_[det] = 1;
      tree.committed.push_back(
          {rec.frame, tree.id, rec.dets[det].box, rec.dets[det].score, rec.dets[det].class_id});
      tree.committed_miss.push_back(kMissNone);
      tree.committed_pred.push_back(opt_.output_missed_frames ? mb : kNoBox);
    } else if (det == kMiss && opt_.output_missed_frames) {
      // A frame without a predicted box is kept (kMissNoBox) for the bridging at output.
      tree.committed.push_back({rec.frame, tree.id, FromArray(mb), 0.0});
      tree.committed_miss.push_back(mb[2] >= 0 ? kMissPredicted : kMissNoBox);
      tree.committed_pred.push_back(mb);
    }
  };
  // Trees of the global hypothesis first.
  tree_order_.clear();
  for (size_t t = 0; t < trees_.size(); ++t) {
    Tree& tree = trees_[t];
    int sel = -1;
    for (int l = tree.leaf_begin; l < tree.leaf_end; ++l) {
      if (leaves_[l].selected) sel = l;
    }
    if (sel >= 0) {
      if (leaves_[sel].det[slot] != kAbsent) keep_through(tree, leaves_[sel].det[slot]);
    } else {
      tree_order_.push_back(static_cast<int>(t));
    }
  }
  // Then the others, by decreasing best score (ties: older tree first).
  std::sort(tree_order_.begin(), tree_order_.end(), [&](int a, int b) {
    if (trees_[a].best_score != trees_[b].best_score) return trees_[a].best_score > trees_[b].best_score;
    return a < b;
  });
  for (int t : tree_order_) {
    Tree& tree = trees_[t];
    int best = -1;
    for (int l = tree.leaf_begin; l < tree.leaf_end; ++l) {
      const int32_t d = leaves_[l].det[slot];
      if (d >= 0 && claimed_[d]) continue;
      if (best < 0 || leaves_[l].score > leaves_[best].score) best = l;
    }
    if (best < 0) {
      tree.alive = false;
      continue;
    }
    if (leaves_[best].det[slot] != kAbsent) keep_through(tree, leaves_[best].det[slot]);
  }
}

std::vector<TrackBox> MhtAssociator::Finish() {
  if (!finished_called_) {
    finished_called_ = true;
    // Resolve the delayed decisions: commit every frame still in the window, oldest first.
    for (int s = std::max(0, step_ - opt_.n_scan + 1); s <= step_; ++s) {
      Commit(s);
      Compact();
    }
    for (Tree& tree : trees_) {
      tree.alive = false;
      RetireTree(tree);
    }
    trees_.clear();
    leaves_.clear();
    std::sort(finished_.begin(), finished_.end(), [](const TrackBox& a, const TrackBox& b) {
      return a.frame != b.frame ? a.frame < b.frame : a.id < b.id;
    });
  }
  return finished_;
}

// The trees ever confirmed whose leaf is in the current best global hypothesis and has not
// ended: that leaf's detection on the last frame, or its predicted box there (confidence 0).
std::vector<TrackBox> MhtAssociator::ConfirmedTracks() const {
  std::vector<TrackBox> out;
  if (step_ < 0 || finished_called_) return out;
  const int slot = step_ % window_;
  const FrameRecord& rec = ring_[slot];
  for (const Tree& tree : trees_) {
    if (!tree.alive || !tree.ever_confirmed) continue;
    const Leaf* sel = nullptr;
    for (int l = tree.leaf_begin; l < tree.leaf_end; ++l)
      if (leaves_[l].selected) sel = &leaves_[l];
    if (!sel || sel->terminated) continue;
    TrackBox r;
    r.frame = rec.frame;
    r.id = tree.id;
    const int32_t d = sel->det[slot];
    if (d >= 0) {
      r.box = rec.dets[d].box;
      r.confidence = rec.dets[d].score;
      r.class_id = rec.dets[d].class_id;
    } else {
      BoundingBox b;
      if (!sel->state || !scorer_->PredictedBox(*sel->state, &b)) continue;
      r.box = b;
      r.confidence = 0;
      // The class of the latest detection: in the window, newest first, else the committed path.
      r.class_id = 0;
      for (int back = 1; back < window_ && back <= step_ && r.class_id == 0; ++back) {
        const int s2 = (step_ - back) % window_;
        if (sel->det[s2] >= 0) r.class_id = ring_[s2].dets[sel->det[s2]].class_id;
      }
      for (size_t k = tree.committed.size(); k-- > 0 && r.class_id == 0;)
        if (tree.committed_miss[k] == kMissNone) r.class_id = tree.committed[k].class_id;
    }
    out.push_back(r);
  }
  std::sort(out.begin(), out.end(), [](const TrackBox& a, const TrackBox& b) { return a.id < b.id; });
  return out;
}

std::map<std::string, double> MhtAssociator::Stats() const {
  std::map<std::string, double> s;
  const double f = frames_ > 0 ? static_cast<double>(frames_) : 1.0;
  s["frames"] = static_cast<double>(frames_);
  s["trees"] = static_cast<double>(trees_.size());
  s["trees_created"] = static_cast<double>(trees_created_);
  s["trees_confirmed"] = static_cast<double>(trees_confirmed_);
  s["hypotheses_mean"] = leaves_sum_ / f;
  s["hypotheses_max"] = leaves_max_;
  s["clusters_mean"] = clusters_sum_ / f;
  s["clusters_max"] = clusters_max_;
  s["cluster_leaves_max"] = cluster_leaves_max_;
  s["mwis_exact"] = static_cast<double>(mwis_exact_);
  s["mwis_fallbacks"] = static_cast<double>(mwis_fallbacks_);
  s["mwis_local"] = static_cast<double>(mwis_local_);
  s["mwis_local_improved"] = static_cast<double>(mwis_local_improved_);
  s["pruned_frames"] = static_cast<double>(pruned_frames_);
  s["solver_nodes"] = static_cast<double>(solver_nodes_);
  s["solver_time_total_ms"] = solver_time_total_ms_;
  s["solver_time_max_ms"] = solver_time_max_ms_;
  MergeCounters(ScoringCounters(hypothesiser_.counters(), *scorer_), &s);
  return s;
}

}  // namespace

std::unique_ptr<Associator> MakeMhtAssociator(const MhtOptions& options,
                                              std::unique_ptr<SignatureComparator> scorer) {
  return std::make_unique<MhtAssociator>(options, std::move(scorer));
}

}  // namespace skytrack::tracker::mht
