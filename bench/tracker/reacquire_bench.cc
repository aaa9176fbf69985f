// Time of one frame's re-acquisition matching (tracker/reacquire.h, issue 24 point 7): 10 newly
// confirmed tracks against 10, 100 or 1000 stored identities (the goal: below 1 ms per frame at
// 100 on one core).
//
// Scene: identities lost over the last 0-40 s, scattered over a 500 m x 500 m ground area (a
// camera footprint and its surroundings), one in five a car (40 m/s reach), the rest persons
// (8 m/s), each with its last velocity and a gallery of 5 embeddings of 128 floats. The 10 new
// tracks: 5 of them return near an identity (its predicted position + 3 m, a noisy copy of its
// embedding), 5 are strangers. The appearance scorer is what a Siamese comparator would do: the
// smallest squared Euclidean distance to the gallery as an llr ((1.0 - d2) / 0.1, a calibrated-
// looking slope), so the cost of scoring every pair in the gate is counted. Each iteration is one
// Match; the identities it matched are stored again afterwards (timed, 5 Adds), so every
// iteration sees the same store. Counters: pairs_in_gate (pairs of one class in the gate, each scored, per frame), matched
// (per frame).
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "tracker/reacquire.h"

namespace skytrack::tracker {
namespace {

constexpr int kDim = 128, kGallery = 5, kNewTracks = 10;
constexpr double kNow = 100.0;

std::vector<float> RandomUnit(std::mt19937& rng) {
  std::normal_distribution<float> n(0.f, 1.f);
  std::vector<float> v(kDim);
  double s = 0;
  for (float& x : v) {
    x = n(rng);
    s += x * x;
  }
  for (float& x : v) x = static_cast<float>(x / std::sqrt(s));
  return v;
}

std::vector<float> Noisy(const std::vector<float>& v, std::mt19937& rng, float sd) {
  std::normal_distribution<float> n(0.f, sd);
  std::vector<float> out = v;
  for (float& x : out) x += n(rng);
  return out;
}

class EmbeddingScorer final : public AppearanceScorer {
 public:
  mutable long calls = 0;  // pairs scored (the pairs in the gate of one class)
  double Llr(const NewTrack& t, const LostIdentity& i) const override {
    ++calls;
    if (t.features.empty() || i.gallery.empty()) return 0.0;
    const std::vector<float>& q = t.features.back().values;
    double best = 1e300;
    for (const AppearanceFeature& g : i.gallery) {
      double d2 = 0;
      for (size_t k = 0; k < q.size(); ++k) {
        const double d = q[k] - g.values[k];
        d2 += d * d;
      }
      best = std::min(best, d2);
    }
    return (1.0 - best) / 0.1;
  }
};

struct Scene {
  std::vector<LostIdentity> lost;
  std::vector<NewTrack> tracks;
};

Scene MakeScene(int identities) {
  std::mt19937 rng(12345u + static_cast<unsigned>(identities));
  std::uniform_real_distribution<double> pos(0, 500), age(0, 40), heading(0, 6.283185307179586);
  Scene s;
  for (int i = 0; i < identities; ++i) {
    LostIdentity l;
    l.id = i + 1;
    l.class_id = i % 5 == 0 ? 3 : 1;
    l.last_seen_s = kNow - 1.0 - age(rng);
    l.last_seen_frame = static_cast<int>(l.last_seen_s * 5);
    l.state.frame = ReacquireFrame::kGround;
    l.state.x = pos(rng);
    l.state.y = pos(rng);
    l.state.cov_xx = l.state.cov_yy = 4.0;
    const double speed = l.class_id == 3 ? 15.0 : 1.2, h = heading(rng);
    l.state.vx = speed * std::cos(h);
    l.state.vy = speed * std::sin(h);
    const std::vector<float> look = RandomUnit(rng);
    for (int g = 0; g < kGallery; ++g)
      l.gallery.push_back({AppearanceFeature::Kind::kEmbedding, Noisy(look, rng, 0.02f)});
    s.lost.push_back(std::move(l));
  }
  for (int k = 0; k < kNewTracks; ++k) {
    NewTrack t;
    t.key = 1000 + k;
    t.hits = 3;
    t.first_seen_s = kNow;
    t.first_seen_frame = static_cast<int>(kNow * 5);
    t.state.frame = ReacquireFrame::kGround;
    t.state.cov_xx = t.state.cov_yy = 4.0;
    if (k < 5 && k < identities) {  // a returning target
      const LostIdentity& l = s.lost[static_cast<size_t>(k * identities / 5)];
      const double dt = kNow - l.last_seen_s;
      t.class_id = l.class_id;
      t.state.x = l.state.x + l.state.vx * dt + 3.0;
      t.state.y = l.state.y + l.state.vy * dt;
      t.features.push_back(
          {AppearanceFeature::Kind::kEmbedding, Noisy(l.gallery.back().values, rng, 0.02f)});
    } else {  // a stranger
      t.class_id = k % 4 == 0 ? 3 : 1;
      t.state.x = pos(rng);
      t.state.y = pos(rng);
      t.features.push_back({AppearanceFeature::Kind::kEmbedding, RandomUnit(rng)});
    }
    s.tracks.push_back(std::move(t));
  }
  return s;
}

void BM_ReacquireMatch(benchmark::State& state) {
  const int identities = static_cast<int>(state.range(0));
  const Scene scene = MakeScene(identities);
  ReacquireOptions o;
  o.capacity = 100000;
  IdentityStore store(o);
  for (const LostIdentity& l : scene.lost) store.Add(l);
  const EmbeddingScorer scorer;
  double matched = 0;
  long frames = 0;
  for (auto _ : state) {
    const std::vector<ReacquireMatch> m = store.Match(scene.tracks, kNow, scorer);
    benchmark::DoNotOptimize(m.data());
    for (const ReacquireMatch& x : m) store.Add(scene.lost[static_cast<size_t>(x.id - 1)]);
    matched += static_cast<double>(m.size());
    ++frames;
  }
  const double n = static_cast<double>(std::max(frames, 1L));
  state.counters["matched"] = matched / n;
  state.counters["pairs_in_gate"] = static_cast<double>(scorer.calls) / n;
}

BENCHMARK(BM_ReacquireMatch)->ArgName("identities")->Arg(10)->Arg(100)->Arg(1000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skytrack::tracker
