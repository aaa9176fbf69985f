// Similarity fuser's gate region: the intersection of its gating children's regions.
#include "tracker/fuser.h"

#include <memory>
#include <optional>
#include <random>

#include <gtest/gtest.h>

#include "tracker/pixel_ekf.h"
#include "tracker/ssd.h"

namespace skytrack::tracker {
namespace {

FrameContext Frame(int f) {
  FrameContext c;
  c.frame = f;
  c.t_s = (f - 1) / 30.0;
  c.dt_s = 1 / 30.0;
  c.image_width_px = 1920;
  c.image_height_px = 1080;
  return c;
}

Observation Obs(double cx, double cy, double w = 30, double h = 60) {
  Observation o;
  o.detection.box = {cx - 0.5 * w, cy - 0.5 * h, w, h};
  return o;
}

class EmptyState final : public SignatureState {
 public:
  std::unique_ptr<SignatureState> Clone() const override { return std::make_unique<EmptyState>(); }
};

// A gating comparator with a fixed gate box (or none): in the gate iff the centre is in the box.
class BoxGate final : public SignatureComparator {
 public:
  BoxGate(BoundingBox box, bool has_region) : box_(box), has_region_(has_region) {}
  std::string name() const override { return "box"; }
  std::unique_ptr<SignatureState> Initiate(const Observation&, const FrameContext&) const override {
    return std::make_unique<EmptyState>();
  }
  void Predict(SignatureState&, const FrameContext&) const override {}
  Score Compare(const SignatureState&, const Observation& obs, const FrameContext&) const override {
    Score s;
    const double cx = obs.detection.box.cx_px(), cy = obs.detection.box.cy_px();
    s.in_gate = cx >= box_.x_px && cx <= box_.x_px + box_.w_px && cy >= box_.y_px &&
                cy <= box_.y_px + box_.h_px;
    return s;
  }
  std::unique_ptr<SignatureState> Update(const SignatureState&, const Observation&,
                                         const FrameContext&) const override {
    return std::make_unique<EmptyState>();
  }
  bool GateRegion(const SignatureState&, const FrameContext&, BoundingBox* region) const override {
    if (has_region_) *region = box_;
    return has_region_;
  }

 private:
  BoundingBox box_;
  bool has_region_;
};

// A comparator whose predicted and output boxes are fixed (or absent).
class FixedBoxes final : public SignatureComparator {
 public:
  FixedBoxes(std::optional<BoundingBox> predicted, std::optional<BoundingBox> output)
      : predicted_(predicted), output_(output) {}
  std::string name() const override { return "boxes"; }
  std::unique_ptr<SignatureState> Initiate(const Observation&, const FrameContext&) const override {
    return std::make_unique<EmptyState>();
  }
  void Predict(SignatureState&, const FrameContext&) const override {}
  Score Compare(const SignatureState&, const Observation&, const FrameContext&) const override {
    return {};
  }
  std::unique_ptr<SignatureState> Update(const SignatureState&, const Observation&,
                                         const FrameContext&) const override {
    return std::make_unique<EmptyState>();
  }
  bool PredictedBox(const SignatureState&, BoundingBox* box) const override {
    if (predicted_) *box = *predicted_;
    return predicted_.has_value();
  }
  bool OutputBox(const SignatureState& state, BoundingBox* box) const override {
    if (!output_) return SignatureComparator::OutputBox(state, box);
    *box = *output_;
    return true;
  }

 private:
  std::optional<BoundingBox> predicted_, output_;
};

SimilarityFuser Fuse(std::unique_ptr<SignatureComparator> a, bool a_gates,
                     std::unique_ptr<SignatureComparator> b, bool b_gates) {
  std::vector<SimilarityFuser::Child> c;
  c.push_back({std::move(a), 0.5, a_gates});
  c.push_back({std::move(b), 0.5, b_gates});
  return SimilarityFuser(std::move(c));
}

// The fused state's predicted box and its output box on a missed frame are each the first
// child's that has one; a child without its own output box writes out its predicted box.
TEST(FuserBoxes, PredictedAndOutputBoxesComeFromTheFirstChildThatHasOne) {
  const BoundingBox p1{1, 2, 3, 4}, o1{5, 6, 7, 8}, p2{9, 10, 11, 12};
  const SimilarityFuser f = Fuse(std::make_unique<FixedBoxes>(p1, o1), true,
                                 std::make_unique<FixedBoxes>(p2, std::nullopt), false);
  auto st = f.Initiate(Obs(0, 0), Frame(1));
  BoundingBox b;
  ASSERT_TRUE(f.PredictedBox(*st, &b));
  EXPECT_DOUBLE_EQ(b.x_px, 1);
  ASSERT_TRUE(f.OutputBox(*st, &b));
  EXPECT_DOUBLE_EQ(b.x_px, 5);
  const SimilarityFuser g = Fuse(std::make_unique<FixedBoxes>(std::nullopt, std::nullopt), true,
                                 std::make_unique<FixedBoxes>(p2, std::nullopt), false);
  auto sg = g.Initiate(Obs(0, 0), Frame(1));
  ASSERT_TRUE(g.OutputBox(*sg, &b));
  EXPECT_DOUBLE_EQ(b.x_px, 9);
  ASSERT_TRUE(g.PredictedBox(*sg, &b));
  EXPECT_DOUBLE_EQ(b.x_px, 9);
}

TEST(FuserGateRegion, IsTheIntersectionOfTheGatingChildrensRegions) {
  const SimilarityFuser f = Fuse(std::make_unique<BoxGate>(BoundingBox{10, 20, 100, 50}, true), true,
                                 std::make_unique<BoxGate>(BoundingBox{60, 0, 100, 40}, true), true);
  auto st = f.Initiate(Obs(0, 0), Frame(1));
  BoundingBox r;
  ASSERT_TRUE(f.GateRegion(*st, Frame(1), &r));
  EXPECT_DOUBLE_EQ(r.x_px, 60);
  EXPECT_DOUBLE_EQ(r.y_px, 20);
  EXPECT_DOUBLE_EQ(r.w_px, 50);
  EXPECT_DOUBLE_EQ(r.h_px, 20);
  // Disjoint boxes: an empty (zero-width) region; nothing passes the fused gate either.
  const SimilarityFuser g = Fuse(std::make_unique<BoxGate>(BoundingBox{0, 0, 10, 10}, true), true,
                                 std::make_unique<BoxGate>(BoundingBox{20, 0, 10, 10}, true), true);
  auto sg = g.Initiate(Obs(0, 0), Frame(1));
  ASSERT_TRUE(g.GateRegion(*sg, Frame(1), &r));
  EXPECT_DOUBLE_EQ(r.w_px, 0);
  for (double x = -5; x <= 35; x += 0.5) {
    EXPECT_FALSE(g.Compare(*sg, Obs(x, 5, 0, 0), Frame(1)).in_gate) << x;
  }
}

TEST(FuserGateRegion, NoRegionWithoutGatingChildOrWhenAGatingChildHasNone) {
  BoundingBox r;
  // The only region belongs to a child that does not gate.
  const SimilarityFuser a = Fuse(std::make_unique<BoxGate>(BoundingBox{0, 0, 10, 10}, true), false,
                                 std::make_unique<SsdComparator>(), false);
  EXPECT_FALSE(a.GateRegion(*a.Initiate(Obs(0, 0), Frame(1)), Frame(1), &r));
  // A gating child without a region.
  const SimilarityFuser b = Fuse(std::make_unique<BoxGate>(BoundingBox{0, 0, 10, 10}, true), true,
                                 std::make_unique<BoxGate>(BoundingBox{0, 0, 10, 10}, false), true);
  EXPECT_FALSE(b.GateRegion(*b.Initiate(Obs(0, 0), Frame(1)), Frame(1), &r));
  // A non-gating child's region is ignored.
  const SimilarityFuser c = Fuse(std::make_unique<BoxGate>(BoundingBox{0, 0, 10, 10}, true), true,
                                 std::make_unique<BoxGate>(BoundingBox{5, 5, 1, 1}, true), false);
  ASSERT_TRUE(c.GateRegion(*c.Initiate(Obs(0, 0), Frame(1)), Frame(1), &r));
  EXPECT_DOUBLE_EQ(r.w_px, 10);
}

// The paper's EKF + SSD fusion: the region is the EKF's, and every detection the fused gate
// passes has its centre in it.
TEST(FuserGateRegion, KinematicVisualFusionPassesNoDetectionOutsideItsRegion) {
  auto fused = MakeKinematicVisualFuser(std::make_unique<PixelEkfComparator>(),
                                        std::make_unique<SsdComparator>());
  const PixelEkfComparator ekf;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 15);
  long passed = 0;
  for (int c = 0; c < 50; ++c) {
    const Observation first = Obs(300 + 20 * c, 500);
    auto st = fused->Initiate(first, Frame(1));
    auto est = ekf.Initiate(first, Frame(1));
    fused->Predict(*st, Frame(3));
    ekf.Predict(*est, Frame(3));
    BoundingBox r, er;
    ASSERT_TRUE(fused->GateRegion(*st, Frame(3), &r));
    ASSERT_TRUE(ekf.GateRegion(*est, Frame(3), &er));
    EXPECT_DOUBLE_EQ(r.x_px, er.x_px);
    EXPECT_NEAR(r.x_px + r.w_px, er.x_px + er.w_px, 1e-9);
    for (int d = 0; d < 40; ++d) {
      const double nx = n(rng), ny = n(rng), nw = n(rng), nh = n(rng);  // fixed draw order
      const Observation o = Obs(300 + 20 * c + nx, 500 + ny, 30 + nw / 5, 60 + nh / 5);
      if (!fused->Compare(*st, o, Frame(3)).in_gate) continue;
      ++passed;
      const double cx = o.detection.box.cx_px(), cy = o.detection.box.cy_px();
      EXPECT_TRUE(cx >= r.x_px && cx <= r.x_px + r.w_px && cy >= r.y_px && cy <= r.y_px + r.h_px);
    }
  }
  EXPECT_GT(passed, 100);
}

}  // namespace
}  // namespace skytrack::tracker
