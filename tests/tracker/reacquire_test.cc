// The store of lost identities and its matching step (tracker/reacquire.h, issue 24): the
// reachability gate, the kinematic log-likelihood ratio, the one-to-one assignment, forgetting,
// the pixel frame, classes, determinism and the options' rules.
#include "tracker/reacquire.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "tracker/geo_ekf.h"

namespace skytrack::tracker {
namespace {

constexpr int kPerson = 1, kCar = 3;

ReacquireState Ground(double x, double y, double var = 1.0) {
  ReacquireState s;
  s.frame = ReacquireFrame::kGround;
  s.x = x;
  s.y = y;
  s.cov_xx = s.cov_yy = var;
  s.cov_xy = 0;
  return s;
}

ReacquireState Pixel(double x, double y, double var = 4.0) {
  ReacquireState s = Ground(x, y, var);
  s.frame = ReacquireFrame::kPixel;
  return s;
}

LostIdentity Lost(int id, double t, ReacquireState state, int class_id = kPerson) {
  LostIdentity l;
  l.id = id;
  l.class_id = class_id;
  l.last_seen_s = t;
  l.last_seen_frame = static_cast<int>(t * 5);
  l.state = state;
  return l;
}

NewTrack Candidate(long key, double t, ReacquireState state, int class_id = kPerson, int hits = 3) {
  NewTrack n;
  n.key = key;
  n.class_id = class_id;
  n.first_seen_s = t;
  n.first_seen_frame = static_cast<int>(t * 5);
  n.state = state;
  n.hits = hits;
  return n;
}

// Appearance llr from a table (track key, identity id) -> llr; 0 elsewhere.
class TableScorer final : public AppearanceScorer {
 public:
  explicit TableScorer(std::map<std::pair<long, int>, double> table) : table_(std::move(table)) {}
  double Llr(const NewTrack& t, const LostIdentity& i) const override {
    auto it = table_.find({t.key, i.id});
    return it == table_.end() ? 0.0 : it->second;
  }

 private:
  std::map<std::pair<long, int>, double> table_;
};

const NullAppearanceScorer kNull;

TEST(Reacquire, TargetAbsentTenSecondsWithinReachTakesItsId) {
  IdentityStore store;
  store.Add(Lost(7, 100.0, Ground(0, 0)));
  const auto m = store.Match({Candidate(42, 110.0, Ground(20, 5))}, 110.0, kNull);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].track_key, 42);
  EXPECT_EQ(m[0].id, 7);
  EXPECT_GT(m[0].score, 0.0);
  EXPECT_EQ(m[0].appearance_llr, 0.0);
  EXPECT_FALSE(store.Contains(7));  // a matched identity leaves the store
  EXPECT_EQ(store.Stats().at("reacquire_matched"), 1);
  EXPECT_EQ(store.Stats().at("reacquire_stored_now"), 0);
}

TEST(Reacquire, WalkerBeyondReachIsRefusedByTheGate) {
  IdentityStore store;
  store.Add(Lost(3, 0.0, Ground(0, 0)));
  const auto m = store.Match({Candidate(1, 5.0, Ground(300, 0))}, 5.0, kNull);
  EXPECT_TRUE(m.empty());
  EXPECT_TRUE(store.Contains(3));
  EXPECT_EQ(store.Stats().at("reacquire_refused_by_gate"), 1);
  EXPECT_EQ(store.Stats().at("reacquire_matched"), 0);
}

TEST(Reacquire, AVehicleReachesFartherThanAWalker) {
  // 150 m in 5 s: beyond a person (r = 8 * 5 + 3 sigma), within a car (r = 40 * 5 + 3 sigma)
  // that drove east at 25 m/s (its last velocity takes it to 125 m).
  IdentityStore store;
  store.Add(Lost(1, 0.0, Ground(0, 0), kPerson));
  ReacquireState car = Ground(0, 0);
  car.vx = 25;
  store.Add(Lost(2, 0.0, car, kCar));
  const auto m = store.Match({Candidate(10, 5.0, Ground(150, 0), kPerson),
                              Candidate(11, 5.0, Ground(150, 0), kCar)},
                             5.0, kNull);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].track_key, 11);
  EXPECT_EQ(m[0].id, 2);
  EXPECT_EQ(store.Stats().at("reacquire_refused_by_class"), 2);
  EXPECT_EQ(store.Stats().at("reacquire_refused_by_gate"), 1);
}

TEST(Reacquire, AVehicleDoesNotComeBackBehindItself) {
  // In reach (125 m of 200), but 250 m from where its velocity takes it: refused by the score.
  IdentityStore store;
  ReacquireState car = Ground(0, 0);
  car.vx = 25;
  store.Add(Lost(2, 0.0, car, kCar));
  EXPECT_TRUE(store.Match({Candidate(11, 5.0, Ground(-125, 0), kCar)}, 5.0, kNull).empty());
  EXPECT_EQ(store.Stats().at("reacquire_refused_by_threshold"), 1);
}

TEST(Reacquire, KinematicLlrIsTheDensityAgainstTheReachableDisc) {
  // Zero covariances (floor 1 m), dt = 1 s, a person (8 m/s), d = (3, 4):
  // P = I, r = 8 + 3 = 11, S = (1 + (8/3)^2) I.
  ReacquireOptions o;
  LostIdentity l = Lost(1, 0.0, Ground(0, 0, 0.0));
  NewTrack n = Candidate(1, 1.0, Ground(3, 4, 0.0));
  double llr = 0;
  ASSERT_TRUE(ReacquireKinematics(o, l, n, &llr));
  const double pi = std::acos(-1.0);
  const double s = 1.0 + (8.0 / 3.0) * (8.0 / 3.0);
  const double expected = -std::log(2 * pi) - 0.5 * std::log(s * s) - 0.5 * 25.0 / s +
                          std::log(pi * 11.0 * 11.0);
  EXPECT_NEAR(llr, expected, 1e-12);
  // Just inside and just outside r.
  n.state = Ground(10.99, 0, 0.0);
  EXPECT_TRUE(ReacquireKinematics(o, l, n, &llr));
  n.state = Ground(11.01, 0, 0.0);
  EXPECT_FALSE(ReacquireKinematics(o, l, n, &llr));
  // A candidate seen before the identity was lost is not the same target.
  n.state = Ground(0, 0, 0.0);
  n.first_seen_s = -0.2;
  EXPECT_FALSE(ReacquireKinematics(o, l, n, &llr));
}

TEST(Reacquire, ADifferentLookingTargetWhereItLeftDoesNotTakeIt) {
  IdentityStore store;
  store.Add(Lost(5, 0.0, Ground(0, 0)));
  const TableScorer unlike({{{1, 5}, -10.0}});
  EXPECT_TRUE(store.Match({Candidate(1, 8.0, Ground(1, 1))}, 8.0, unlike).empty());
  EXPECT_TRUE(store.Contains(5));
  EXPECT_EQ(store.Stats().at("reacquire_refused_by_threshold"), 1);
}

TEST(Reacquire, LookalikesAreAssignedOneToOneByTotalScore) {
  // Two look-alikes come back at the same place. Track 10 looks a little more like identity 1
  // (5.0) than like 2 (4.9); track 11 looks like 1 (4.8) and hardly like 2 (0.5). First come first
  // served (or best pair first) gives 10 -> 1, 11 -> 2 (total 5.5); the assignment gives
  // 10 -> 2, 11 -> 1 (total 9.7).
  IdentityStore store;
  store.Add(Lost(1, 0.0, Ground(0, 0)));
  store.Add(Lost(2, 0.0, Ground(0, 0)));
  const TableScorer scorer({{{10, 1}, 5.0}, {{10, 2}, 4.9}, {{11, 1}, 4.8}, {{11, 2}, 0.5}});
  const auto m = store.Match({Candidate(10, 6.0, Ground(2, 0)), Candidate(11, 6.0, Ground(2, 0))},
                             6.0, scorer);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].track_key, 10);
  EXPECT_EQ(m[0].id, 2);
  EXPECT_EQ(m[1].track_key, 11);
  EXPECT_EQ(m[1].id, 1);
  EXPECT_EQ(store.size(), 0u);
}

TEST(Reacquire, OneIdentityGoesToOneTrackOnly) {
  IdentityStore store;
  store.Add(Lost(1, 0.0, Ground(0, 0)));
  const TableScorer scorer({{{10, 1}, 3.0}, {{11, 1}, 6.0}});
  const auto m = store.Match({Candidate(10, 4.0, Ground(1, 0)), Candidate(11, 4.0, Ground(1, 0))},
                             4.0, scorer);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].track_key, 11);
  EXPECT_EQ(m[0].id, 1);
}

TEST(Reacquire, ForgetsByAge) {
  IdentityStore store;  // max_absence_s 60
  store.Add(Lost(1, 0.0, Ground(0, 0)));
  store.Add(Lost(2, 10.0, Ground(0, 0)));
  store.Add(Lost(3, 50.0, Ground(0, 0)));
  store.Forget(70.0);  // 70 and 60 s absent: 60 is not longer than 60, kept
  EXPECT_FALSE(store.Contains(1));
  EXPECT_TRUE(store.Contains(2));
  EXPECT_TRUE(store.Contains(3));
  EXPECT_EQ(store.Stats().at("reacquire_forgotten_by_age"), 1);
  // Match forgets first: identity 2, 61 s absent at 71 s, cannot be matched any more.
  const auto m = store.Match({Candidate(9, 71.0, Ground(0, 0))}, 71.0, kNull);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].id, 3);
  EXPECT_EQ(store.Stats().at("reacquire_forgotten_by_age"), 2);
}

TEST(Reacquire, ForgetsByCapacityTheOneSeenLongestAgoFirst) {
  ReacquireOptions o;
  o.capacity = 2;
  IdentityStore store(o);
  store.Add(Lost(1, 5.0, Ground(0, 0)));
  store.Add(Lost(2, 3.0, Ground(0, 0)));
  store.Add(Lost(3, 4.0, Ground(0, 0)));  // full: 2 (seen at 3 s) goes
  EXPECT_TRUE(store.Contains(1));
  EXPECT_FALSE(store.Contains(2));
  EXPECT_TRUE(store.Contains(3));
  store.Add(Lost(9, 4.0, Ground(0, 0)));  // 3 and 9 both seen at 4 s: the smaller id goes
  EXPECT_TRUE(store.Contains(1));
  EXPECT_FALSE(store.Contains(3));
  EXPECT_TRUE(store.Contains(9));
  EXPECT_EQ(store.Stats().at("reacquire_forgotten_by_capacity"), 2);
  EXPECT_EQ(store.Stats().at("reacquire_stored"), 4);
}

TEST(Reacquire, AddKeepsTheLatestGalleryAndReplacesTheSameId) {
  ReacquireOptions o;
  o.gallery_size = 2;
  IdentityStore store(o);
  LostIdentity l = Lost(4, 1.0, Ground(0, 0));
  for (float v : {1.f, 2.f, 3.f}) l.gallery.push_back({AppearanceFeature::Kind::kEmbedding, {v}});
  store.Add(l);
  const auto& g = store.identities().at(4).gallery;
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].values[0], 2.f);
  EXPECT_EQ(g[1].values[0], 3.f);
  store.Add(Lost(4, 2.0, Ground(5, 5)));
  EXPECT_EQ(store.size(), 1u);
  EXPECT_EQ(store.identities().at(4).last_seen_s, 2.0);
  LostIdentity bad = Lost(5, 1.0, Ground(0, 0));
  bad.state.x = std::nan("");
  EXPECT_THROW(store.Add(bad), std::invalid_argument);
  bad = Lost(5, 1.0, Ground(0, 0, -1.0));
  EXPECT_THROW(store.Add(bad), std::invalid_argument);
}

TEST(Reacquire, WithoutMetadataPixelReachGrowsWithElapsedTime) {
  // 300 px away: beyond reach after 2 s (r = 100 * 2 + 3 sigma), within it after 6 s.
  IdentityStore early;
  early.Add(Lost(1, 0.0, Pixel(100, 100)));
  EXPECT_TRUE(early.Match({Candidate(1, 2.0, Pixel(400, 100))}, 2.0, kNull).empty());
  EXPECT_EQ(early.Stats().at("reacquire_refused_by_gate"), 1);
  IdentityStore late;
  late.Add(Lost(1, 0.0, Pixel(100, 100)));
  const auto m = late.Match({Candidate(1, 6.0, Pixel(400, 100))}, 6.0, kNull);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].id, 1);
  // Ground and pixel states are never compared.
  IdentityStore mixed;
  mixed.Add(Lost(1, 0.0, Pixel(100, 100)));
  EXPECT_TRUE(mixed.Match({Candidate(1, 6.0, Ground(100, 100))}, 6.0, kNull).empty());
  EXPECT_EQ(mixed.Stats().at("reacquire_refused_by_gate"), 1);
}

TEST(Reacquire, AClassMismatchIsRefused) {
  IdentityStore store;
  store.Add(Lost(1, 0.0, Ground(0, 0), kPerson));
  EXPECT_TRUE(store.Match({Candidate(1, 3.0, Ground(0, 0), kCar)}, 3.0, kNull).empty());
  EXPECT_EQ(store.Stats().at("reacquire_refused_by_class"), 1);
  EXPECT_TRUE(store.Contains(1));
}

TEST(Reacquire, AYoungTrackCannotClaimAnIdentity) {
  IdentityStore store;  // min_hits 3
  store.Add(Lost(1, 0.0, Ground(0, 0)));
  EXPECT_TRUE(store.Match({Candidate(1, 3.0, Ground(0, 0), kPerson, 2)}, 3.0, kNull).empty());
  EXPECT_EQ(store.Stats().at("reacquire_candidates_too_young"), 1);
  EXPECT_THROW(store.Match({Candidate(1, 3.0, Ground(0, 0)), Candidate(1, 3.0, Ground(1, 0))},
                           3.0, kNull),
               std::invalid_argument);
}

// A crowd: 60 identities and 12 candidates in a 200 m square, some of them look-alikes.
struct Crowd {
  std::vector<LostIdentity> lost;
  std::vector<NewTrack> tracks;
};

Crowd MakeCrowd(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0, 200), t(0, 20);
  Crowd c;
  for (int i = 0; i < 60; ++i) c.lost.push_back(Lost(i + 1, t(rng), Ground(pos(rng), pos(rng), 4.0),
                                                     i % 5 == 0 ? kCar : kPerson));
  for (int k = 0; k < 12; ++k)
    c.tracks.push_back(Candidate(100 + k, 25.0, Ground(pos(rng), pos(rng), 4.0),
                                 k % 4 == 0 ? kCar : kPerson));
  return c;
}

// Appearance from a hash of the pair (deterministic, with ties).
class HashScorer final : public AppearanceScorer {
 public:
  double Llr(const NewTrack& t, const LostIdentity& i) const override {
    return static_cast<double>((t.key * 31 + i.id * 17) % 7) - 2.0;
  }
};

TEST(Reacquire, SameInputsGiveTheSameMatchesWhateverTheOrder) {
  const Crowd c = MakeCrowd(7);
  const HashScorer scorer;
  auto run = [&](std::vector<NewTrack> tracks, bool reverse_adds) {
    IdentityStore store;
    std::vector<LostIdentity> lost = c.lost;
    if (reverse_adds) std::reverse(lost.begin(), lost.end());
    for (const LostIdentity& l : lost) store.Add(l);
    auto m = store.Match(tracks, 25.0, scorer);
    return std::make_pair(m, store.Stats());
  };
  const auto [a, sa] = run(c.tracks, false);
  std::vector<NewTrack> shuffled = c.tracks;
  std::mt19937 rng(3);
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  const auto [b, sb] = run(shuffled, true);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].track_key, b[i].track_key);
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].score, b[i].score);  // bit for bit
  }
  EXPECT_EQ(sa, sb);
  // Sorted by key, each identity once.
  for (size_t i = 1; i < a.size(); ++i) EXPECT_LT(a[i - 1].track_key, a[i].track_key);
  // An exact tie (two identical identities, one candidate) gives the same answer every time.
  auto tie = [] {
    IdentityStore store;
    store.Add(Lost(1, 0.0, Ground(0, 0)));
    store.Add(Lost(2, 0.0, Ground(0, 0)));
    return store.Match({Candidate(5, 2.0, Ground(1, 1))}, 2.0, kNull).at(0).id;
  };
  const int first = tie();
  for (int i = 0; i < 5; ++i) EXPECT_EQ(tie(), first);
}

TEST(Reacquire, VehicleClassesAreTheGeoEkfs) {
  for (int c = -1; c <= 13; ++c) EXPECT_EQ(ReacquireIsVehicleClass(c), IsVehicleClass(c)) << c;
}

TEST(Reacquire, OptionsOutOfRangeAreRefusedInTheTablesForm) {
  std::string error;
  EXPECT_TRUE(ReacquireOptions{}.IsValid(&error));
  ReacquireOptions o;
  o.capacity = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "capacity: 0: must be in [1, 1000000]");
  EXPECT_THROW(IdentityStore{o}, std::invalid_argument);
  o = {};
  o.max_absence_s = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "max_absence_s: 0: must be in (0, 86400]");
  o = {};
  o.max_speed_person_m_s = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "max_speed_person_m_s: -1: must be in (0, 1000]");
  o = {};
  o.threshold_llr = std::nan("");
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "threshold_llr: nan: must be a finite number");
  o = {};
  o.min_hits = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "min_hits: 0: must be in [1, 1000]");
  // Every default is the struct's.
  for (const OptionSpec& spec : ReacquireOptionTable().specs()) EXPECT_FALSE(spec.doc.empty());
}

}  // namespace
}  // namespace skytrack::tracker
