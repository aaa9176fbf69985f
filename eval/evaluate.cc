#include "eval/evaluate.h"

#include <algorithm>
#include <cstdio>
#include <ostream>

#include "eval/clear.h"
#include "eval/eao.h"
#include "eval/hota.h"
#include "eval/identity.h"
#include "eval/sequence.h"

namespace skytrack::eval {

SequenceMetrics EvaluateSequence(const SequenceInput& input) {
  const SequenceData seq =
      PrepareSequence(input.name, input.gt, input.tracks, input.gt_source, input.tracks_source);
  SequenceMetrics m;
  m.name = input.name;
  m.hota = ComputeHota(seq);
  m.clear = ComputeClear(seq);
  m.identity = ComputeIdentity(seq);
  m.eao_credits = ComputeEaoCredits(seq);
  m.eao = ComputeEao(m.eao_credits);
  m.num_frames = seq.last_frame;
  m.num_gt_dets = seq.num_gt_dets;
  m.num_tracker_dets = seq.num_tracker_dets;
  m.num_gt_ids = seq.num_gt_ids;
  m.num_tracker_ids = seq.num_tracker_ids;
  return m;
}

SequenceMetrics CombineSequences(const std::vector<SequenceMetrics>& parts, const std::string& name) {
  SequenceMetrics m;
  m.name = name;
  std::vector<const HotaResult*> h;
  std::vector<const ClearResult*> c;
  std::vector<const IdentityResult*> id;
  for (const SequenceMetrics& p : parts) {
    h.push_back(&p.hota);
    c.push_back(&p.clear);
    id.push_back(&p.identity);
    m.eao_credits.insert(m.eao_credits.end(), p.eao_credits.begin(), p.eao_credits.end());
    m.num_frames += p.num_frames;
    m.num_gt_dets += p.num_gt_dets;
    m.num_tracker_dets += p.num_tracker_dets;
    m.num_gt_ids += p.num_gt_ids;
    m.num_tracker_ids += p.num_tracker_ids;
  }
  m.hota = CombineHota(h);
  m.clear = CombineClear(c);
  m.identity = CombineIdentity(id);
  m.eao = ComputeEao(m.eao_credits);
  return m;
}

namespace {
nlohmann::json ToJsonArray(const AlphaArray& a) { return nlohmann::json(std::vector<double>(a.begin(), a.end())); }
nlohmann::json ToJsonArray(const std::array<long, kNumAlphas>& a) {
  return nlohmann::json(std::vector<long>(a.begin(), a.end()));
}
}  // namespace

nlohmann::json MetricsToJson(const SequenceMetrics& m) {
  nlohmann::json j;
  const HotaResult& h = m.hota;
  j["HOTA"] = h.HOTA();
  j["DetA"] = h.DetA();
  j["AssA"] = h.AssA();
  j["LocA"] = h.LocA();
  j["DetRe"] = h.DetRe();
  j["DetPr"] = h.DetPr();
  j["AssRe"] = h.AssRe();
  j["AssPr"] = h.AssPr();
  const ClearResult& c = m.clear;
  j["MOTA"] = c.mota;
  j["MOTP"] = c.motp;
  j["MODA"] = c.moda;
  j["TP"] = c.tp;
  j["FN"] = c.fn;
  j["FP"] = c.fp;
  j["IDSW"] = c.idsw;
  j["Frag"] = c.frag;
  j["MT"] = c.mt;
  j["PT"] = c.pt;
  j["ML"] = c.ml;
  const IdentityResult& i = m.identity;
  j["IDF1"] = i.idf1;
  j["IDP"] = i.idp;
  j["IDR"] = i.idr;
  j["IDTP"] = i.idtp;
  j["IDFN"] = i.idfn;
  j["IDFP"] = i.idfp;
  j["EAO_oUID"] = m.eao.eao_ouid;
  j["EAO_aUID"] = m.eao.eao_auid;
  j["EAO_interval"] = {m.eao.n_lo, m.eao.n_hi};
  j["EAO_curve_oUID"] = m.eao.curve_ouid;
  j["EAO_curve_aUID"] = m.eao.curve_auid;
  const auto alphas = HotaAlphas();
  j["alpha"] = std::vector<double>(alphas.begin(), alphas.end());
  j["HOTA_per_alpha"] = ToJsonArray(h.hota);
  j["DetA_per_alpha"] = ToJsonArray(h.det_a);
  j["AssA_per_alpha"] = ToJsonArray(h.ass_a);
  j["LocA_per_alpha"] = ToJsonArray(h.loc_a);
  j["DetRe_per_alpha"] = ToJsonArray(h.det_re);
  j["DetPr_per_alpha"] = ToJsonArray(h.det_pr);
  j["AssRe_per_alpha"] = ToJsonArray(h.ass_re);
  j["AssPr_per_alpha"] = ToJsonArray(h.ass_pr);
  j["HOTA_TP_per_alpha"] = ToJsonArray(h.tp);
  j["HOTA_FN_per_alpha"] = ToJsonArray(h.fn);
  j["HOTA_FP_per_alpha"] = ToJsonArray(h.fp);
  j["frames"] = m.num_frames;
  j["gt_rows"] = m.num_gt_dets;
  j["tracker_rows"] = m.num_tracker_dets;
  j["gt_ids"] = m.num_gt_ids;
  j["tracker_ids"] = m.num_tracker_ids;
  return j;
}

nlohmann::json EvaluationToJson(const std::vector<SequenceMetrics>& sequences,
                                const SequenceMetrics& overall) {
  nlohmann::json j;
  j["sequences"] = nlohmann::json::object();
  for (const SequenceMetrics& s : sequences) j["sequences"][s.name] = MetricsToJson(s);
  j["OVERALL"] = MetricsToJson(overall);
  return j;
}

void PrintTable(std::ostream& out, const std::vector<const SequenceMetrics*>& rows) {
  size_t name_w = 8;
  for (const auto* r : rows) name_w = std::max(name_w, r->name.size());
  char buf[512];
  const auto pct = [](double v) { return 100.0 * v; };
  // Three blocks keep each line readable on an 100-column terminal.
  std::snprintf(buf, sizeof buf, "%-*s %8s %8s %8s %8s %8s %8s %8s %8s\n", static_cast<int>(name_w),
                "sequence", "HOTA", "DetA", "AssA", "LocA", "DetRe", "DetPr", "AssRe", "AssPr");
  out << buf;
  for (const auto* r : rows) {
    const HotaResult& h = r->hota;
    std::snprintf(buf, sizeof buf, "%-*s %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f\n",
                  static_cast<int>(name_w), r->name.c_str(), pct(h.HOTA()), pct(h.DetA()), pct(h.AssA()),
                  pct(h.LocA()), pct(h.DetRe()), pct(h.DetPr()), pct(h.AssRe()), pct(h.AssPr()));
    out << buf;
  }
  out << '\n';
  std::snprintf(buf, sizeof buf, "%-*s %8s %8s %8s %7s %7s %7s %6s %6s %5s %5s %5s\n",
                static_cast<int>(name_w), "sequence", "MOTA", "MOTP", "MODA", "TP", "FN", "FP", "IDSW",
                "Frag", "MT", "PT", "ML");
  out << buf;
  for (const auto* r : rows) {
    const ClearResult& c = r->clear;
    std::snprintf(buf, sizeof buf, "%-*s %8.3f %8.3f %8.3f %7ld %7ld %7ld %6ld %6ld %5ld %5ld %5ld\n",
                  static_cast<int>(name_w), r->name.c_str(), pct(c.mota), pct(c.motp), pct(c.moda), c.tp,
                  c.fn, c.fp, c.idsw, c.frag, c.mt, c.pt, c.ml);
    out << buf;
  }
  out << '\n';
  std::snprintf(buf, sizeof buf, "%-*s %8s %8s %8s %7s %7s %7s %9s %9s %13s\n", static_cast<int>(name_w),
                "sequence", "IDF1", "IDP", "IDR", "IDTP", "IDFN", "IDFP", "EAO_oUID", "EAO_aUID",
                "EAO_interval");
  out << buf;
  for (const auto* r : rows) {
    const IdentityResult& i = r->identity;
    char interval[64];
    std::snprintf(interval, sizeof interval, "[%d, %d]", r->eao.n_lo, r->eao.n_hi);
    std::snprintf(buf, sizeof buf, "%-*s %8.3f %8.3f %8.3f %7ld %7ld %7ld %9.4f %9.4f %13s\n",
                  static_cast<int>(name_w), r->name.c_str(), pct(i.idf1), pct(i.idp), pct(i.idr), i.idtp,
                  i.idfn, i.idfp, r->eao.eao_ouid, r->eao.eao_auid, interval);
    out << buf;
  }
}

}  // namespace skytrack::eval
