#include "eval/eao.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

namespace skytrack::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Phi(N), N = 1..max L, from the credit lists of one id rule.
std::vector<double> AverageOverlapCurve(const std::vector<const std::vector<double>*>& lists,
                                        int max_len) {
  std::vector<double> sum(max_len, 0.0);
  std::vector<long> count(max_len, 0);
  for (const auto* phi : lists) {
    double prefix = 0;
    for (size_t k = 0; k < phi->size(); ++k) {
      prefix += (*phi)[k];
      sum[k] += prefix / static_cast<double>(k + 1);
      ++count[k];
    }
  }
  std::vector<double> curve(max_len, 0.0);
  for (int n = 0; n < max_len; ++n) curve[n] = count[n] > 0 ? sum[n] / static_cast<double>(count[n]) : 0.0;
  return curve;
}

double MeanOver(const std::vector<double>& curve, int lo, int hi) {
  double s = 0;
  for (int n = lo; n <= hi; ++n) s += curve[n - 1];
  return s / static_cast<double>(hi - lo + 1);
}

}  // namespace

std::vector<EaoCredits> ComputeEaoCredits(const SequenceData& seq) {
  std::vector<EaoCredits> credits(seq.num_gt_ids);
  std::vector<int> owner(seq.num_gt_ids, -1);          // oUID: first tracker id matched to g
  std::vector<int> first_gt(seq.num_tracker_ids, -1);  // aUID: first gt id matched to t
  std::vector<char> shared(seq.num_tracker_ids, 0);    // aUID: t has touched two gt ids
  Matrix w;
  std::vector<int> match_of_row;
  for (const FrameData& fr : seq.frames) {
    const int ng = static_cast<int>(fr.gt_ids.size()), nt = static_cast<int>(fr.tracker_ids.size());
    match_of_row.assign(ng, -1);
    std::vector<double> iou_of_row(ng, 0.0);
    if (nt > 0 && ng > 0) {
      // Maximum total IoU over the admissible pairs (IoU >= 0.5); others weigh 0.
      w = Matrix(ng, nt);
      for (const Overlap& o : fr.overlaps)
        if (o.iou >= 0.5) w(o.g, o.t) = o.iou;
      const Assignment a = SolveMaxWeight(w);
      for (int i = 0; i < ng; ++i) {
        const int j = a.col_of_row[i];
        if (j >= 0 && w(i, j) >= 0.5) {
          match_of_row[i] = j;
          iou_of_row[i] = w(i, j);
        }
      }
    }
    // Update the aUID history with the whole frame first ("in this or an earlier frame").
    for (int i = 0; i < ng; ++i) {
      if (match_of_row[i] < 0) continue;
      const int g = fr.gt_ids[i], t = fr.tracker_ids[match_of_row[i]];
      if (first_gt[t] < 0) {
        first_gt[t] = g;
      } else if (first_gt[t] != g) {
        shared[t] = 1;
      }
    }
    for (int i = 0; i < ng; ++i) {
      const int g = fr.gt_ids[i];
      double c_o = 0, c_a = 0;
      if (match_of_row[i] >= 0) {
        const int t = fr.tracker_ids[match_of_row[i]];
        if (owner[g] < 0) owner[g] = t;
        if (owner[g] == t) c_o = iou_of_row[i];
        if (!shared[t]) c_a = iou_of_row[i];
      }
      credits[g].ouid.push_back(c_o);
      credits[g].auid.push_back(c_a);
    }
  }
  return credits;
}

namespace {
struct Moments {
  double n = 0, mu = 0, s2 = 0;
  std::vector<double> z;
};
Moments LengthMoments(const std::vector<int>& lengths) {
  std::set<int> distinct(lengths.begin(), lengths.end());
  if (distinct.size() < 2)
    throw std::invalid_argument("EAO length density needs at least two distinct lengths");
  Moments m;
  m.n = static_cast<double>(lengths.size());
  for (int l : lengths) m.mu += l;
  m.mu /= m.n;
  for (int l : lengths) m.s2 += (l - m.mu) * (l - m.mu);
  m.s2 /= m.n;
  for (int l : lengths) m.z.push_back((l - m.mu) / std::sqrt(m.s2));
  return m;
}
}  // namespace

double LengthKernelVariance(const std::vector<int>& lengths) {
  const Moments mo = LengthMoments(lengths);
  const double n = mo.n;
  const double g = std::pow(4.0 / (3.0 * n), 2.0 / 5.0);
  const double a = 1.0 / g;
  // Rf2: the plug-in estimate of the integrated squared second derivative (gmm_estimate.m).
  // The term is symmetric in (i, j), so sum_{i<=j} eta_ij f_ij = sum over ordered pairs; equal
  // lengths are grouped (multiplicity c) to keep this O(distinct^2).
  std::map<double, double> z_count;
  for (double z : mo.z) z_count[z] += 1.0;
  const double scale = std::pow(2.0 * kPi, -0.5) * std::sqrt(a) * a * a / (n * n);
  double rf2 = 0;
  for (const auto& [zi, ci] : z_count)
    for (const auto& [zj, cj] : z_count) {
      const double d = zi - zj;
      const double m = d * d * a;
      rf2 += ci * cj * scale * std::exp(-m / 2.0) * (m * m - 6.0 * m + 3.0);
    }
  const double h = std::pow(1.0 / (n * std::sqrt(4.0 * kPi) * rf2), 1.0 / 5.0);
  return mo.s2 * h * h;
}

std::vector<double> LengthDensity(const std::vector<int>& lengths) {
  const double var = LengthKernelVariance(lengths);
  const int max_len = *std::max_element(lengths.begin(), lengths.end());
  std::map<int, long> multiplicity;
  for (int l : lengths) ++multiplicity[l];
  std::vector<double> p(max_len, 0.0);
  double total = 0;
  for (int x = 1; x <= max_len; ++x) {
    double s = 0;
    for (const auto& [l, c] : multiplicity) {
      const double d = x - l;
      s += static_cast<double>(c) * std::exp(-d * d / (2.0 * var));
    }
    p[x - 1] = s;
    total += s;
  }
  for (double& v : p) v /= total;
  return p;
}

std::pair<int, int> EaoInterval(const std::vector<int>& lengths) {
  if (lengths.empty()) return {0, 0};
  const int max_len = *std::max_element(lengths.begin(), lengths.end());
  if (std::set<int>(lengths.begin(), lengths.end()).size() < 2) return {1, max_len};
  const std::vector<double> p = LengthDensity(lengths);
  // Indices are 1-based lengths below; p[x - 1] is the density at x.
  const int peak = static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin()) + 1;
  int lo = peak, hi = peak;
  double mass = p[peak - 1];
  while (mass < 0.5) {
    const bool can_lo = lo > 1, can_hi = hi < max_len;
    if (!can_lo && !can_hi) break;
    if (can_lo && (!can_hi || p[lo - 2] > p[hi])) {
      --lo;
      mass += p[lo - 1];
    } else {
      ++hi;
      mass += p[hi - 1];
    }
  }
  return {lo, hi};
}

EaoResult ComputeEao(const std::vector<EaoCredits>& credits) {
  EaoResult res;
  if (credits.empty()) return res;
  std::vector<int> lengths;
  std::vector<const std::vector<double>*> ouid, auid;
  for (const EaoCredits& c : credits) {
    lengths.push_back(static_cast<int>(c.ouid.size()));
    ouid.push_back(&c.ouid);
    auid.push_back(&c.auid);
  }
  const int max_len = *std::max_element(lengths.begin(), lengths.end());
  if (max_len == 0) return res;
  res.curve_ouid = AverageOverlapCurve(ouid, max_len);
  res.curve_auid = AverageOverlapCurve(auid, max_len);
  const auto [lo, hi] = EaoInterval(lengths);
  res.n_lo = lo;
  res.n_hi = hi;
  res.eao_ouid = MeanOver(res.curve_ouid, lo, hi);
  res.eao_auid = MeanOver(res.curve_auid, lo, hi);
  return res;
}

}  // namespace skytrack::eval
