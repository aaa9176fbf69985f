#include "eval/scorecard.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <ostream>
#include <stdexcept>

#include "eval/clear.h"

namespace skytrack::eval {

const char* ToString(IdentityOutcome outcome) {
  switch (outcome) {
    case IdentityOutcome::kKept: return "kept";
    case IdentityOutcome::kSwitched: return "switched";
    case IdentityOutcome::kLost: return "lost";
    case IdentityOutcome::kNoBefore: return "no_before";
    case IdentityOutcome::kNoAfter: return "no_after";
  }
  return "?";
}

double OutcomeCounts::KeptRate() const {
  const long judged = Judged();
  return judged > 0 ? static_cast<double>(kept) / static_cast<double>(judged)
                    : std::numeric_limits<double>::quiet_NaN();
}

double OutcomeCounts::MeanReacquireDelay() const {
  return reacquired > 0 ? static_cast<double>(reacquire_delay_sum) / static_cast<double>(reacquired)
                        : std::numeric_limits<double>::quiet_NaN();
}

bool ScorecardOptions::IsValid(std::string* error) const {
  constexpr int kMax = 100000;
  const auto bad = [&](const char* field, int v) {
    if (error) *error = std::string(field) + ": " + std::to_string(v) + ": must be in [0, 100000]";
    return false;
  };
  if (look_back_frames < 0 || look_back_frames > kMax) return bad("look_back_frames", look_back_frames);
  if (look_ahead_frames < 0 || look_ahead_frames > kMax) return bad("look_ahead_frames", look_ahead_frames);
  return true;
}

namespace {

// One gt row of an entity: its frame and the (relabelled) tracker id matched to it, -1 if none.
struct Entry {
  int frame;
  int tracker;
};

// An entity's rows over the sequence, in frame order, and the frames of its CLEAR id switches.
struct Timeline {
  std::vector<Entry> rows;
  std::vector<int> switch_frames;
};

// Index of the first row at or after `frame`.
size_t FirstAtOrAfter(const std::vector<Entry>& rows, long long frame) {
  return static_cast<size_t>(
      std::lower_bound(rows.begin(), rows.end(), frame,
                       [](const Entry& e, long long f) { return e.frame < f; }) -
      rows.begin());
}

int ClampFrame(long long f) { return static_cast<int>(std::min<long long>(f, INT_MAX)); }

EntityOutcome ScoreEntity(const Timeline& tl, int gt_file_id, const EventRecord& ev, long long look_back_first,
                          long long window_last, const std::vector<int>& tracker_file_ids) {
  EntityOutcome out;
  out.gt_id = gt_file_id;
  const std::vector<Entry>& rows = tl.rows;
  const size_t at_first = FirstAtOrAfter(rows, ev.first_frame);
  // Before: the last matched row in the look-back.
  for (size_t k = at_first; k-- > 0 && rows[k].frame >= look_back_first;) {
    if (rows[k].tracker < 0) continue;
    out.before_frame = rows[k].frame;
    out.before_track = tracker_file_ids[rows[k].tracker];
    break;
  }
  // During: rows and matched rows inside the event's frames.
  size_t k = at_first;
  for (; k < rows.size() && rows[k].frame <= ev.last_frame; ++k) {
    ++out.event_frames_present;
    if (rows[k].tracker >= 0) ++out.event_frames_tracked;
  }
  // After: the first matched row in the look-ahead.
  bool present_after = false;
  for (; k < rows.size() && rows[k].frame <= window_last; ++k) {
    present_after = true;
    if (rows[k].tracker < 0) continue;
    out.after_frame = rows[k].frame;
    out.after_track = tracker_file_ids[rows[k].tracker];
    out.reacquire_delay_frames = rows[k].frame - ev.last_frame - 1;
    break;
  }
  if (out.before_frame == 0) {
    out.outcome = IdentityOutcome::kNoBefore;
  } else if (out.after_frame > 0) {
    out.outcome = out.after_track == out.before_track ? IdentityOutcome::kKept : IdentityOutcome::kSwitched;
  } else {
    out.outcome = present_after ? IdentityOutcome::kLost : IdentityOutcome::kNoAfter;
  }
  for (int f : tl.switch_frames) {
    if (f >= ev.first_frame && f <= window_last) ++out.id_switches;
    if (f >= look_back_first && f < ev.first_frame) ++out.id_switches_before;
  }
  return out;
}

void Add(const EventScore& e, OutcomeCounts* c) {
  ++c->events;
  c->new_false_tracks += e.new_false_tracks;
  for (const EntityOutcome& o : e.entities) {
    ++c->entities;
    c->id_switches += o.id_switches;
    c->id_switches_before += o.id_switches_before;
    switch (o.outcome) {
      case IdentityOutcome::kKept: ++c->kept; break;
      case IdentityOutcome::kSwitched: ++c->switched; break;
      case IdentityOutcome::kLost: ++c->lost; break;
      case IdentityOutcome::kNoBefore: ++c->no_before; break;
      case IdentityOutcome::kNoAfter: ++c->no_after; break;
    }
    if (o.reacquire_delay_frames >= 0) {
      ++c->reacquired;
      c->reacquire_delay_sum += o.reacquire_delay_frames;
    }
  }
}

const std::string* Param(const EventRecord& e, const std::string& key) {
  for (const auto& [k, v] : e.params)
    if (k == key) return &v;
  return nullptr;
}

std::optional<double> NumberParam(const EventRecord& e, const std::string& key) {
  const std::string* v = Param(e, key);
  if (!v || v->empty()) return std::nullopt;
  char* end = nullptr;
  const double d = std::strtod(v->c_str(), &end);
  if (end != v->c_str() + v->size() || !std::isfinite(d)) return std::nullopt;
  return d;
}

// tan(from / 2) / tan(to / 2): the image scale after over before (> 1 zooming in).
std::optional<double> ZoomScale(const EventRecord& e) {
  const auto from = NumberParam(e, "from_hfov_deg"), to = NumberParam(e, "to_hfov_deg");
  if (!from || !to || !(*from > 0 && *from < 180) || !(*to > 0 && *to < 180)) return std::nullopt;
  const double deg = std::acos(-1.0) / 180.0;
  return std::tan(0.5 * *from * deg) / std::tan(0.5 * *to * deg);
}

std::optional<double> NumericValue(const EventRecord& e, const std::string& param) {
  if (param == "duration_frames") return static_cast<double>(e.last_frame) - e.first_frame + 1;
  if (param == "zoom_factor") {
    const auto s = ZoomScale(e);
    if (!s || *s <= 0) return std::nullopt;
    return std::max(*s, 1.0 / *s);
  }
  return NumberParam(e, param);
}

std::optional<std::string> CategoricalValue(const EventRecord& e, const std::string& param) {
  if (param == "zoom_direction") {
    const auto s = ZoomScale(e);
    if (!s) return std::nullopt;
    return std::string(*s > 1 ? "in" : *s < 1 ? "out" : "none");
  }
  const std::string* v = Param(e, param);
  if (!v) return std::nullopt;
  return *v;
}

std::string FormatEdge(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

ScorecardBin NumericBin(const Binning& b, size_t index) {
  ScorecardBin bin;
  bin.kind = b.kind;
  bin.param = b.param;
  const double inf = std::numeric_limits<double>::infinity();
  bin.lo = index == 0 ? -inf : b.edges[index - 1];
  bin.hi = index == b.edges.size() ? inf : b.edges[index];
  if (index == 0) {
    bin.label = "< " + FormatEdge(bin.hi);
  } else if (index == b.edges.size()) {
    bin.label = ">= " + FormatEdge(bin.lo);
  } else {
    bin.label = "[" + FormatEdge(bin.lo) + ", " + FormatEdge(bin.hi) + ")";
  }
  return bin;
}

}  // namespace

const std::vector<Binning>& ScorecardBinnings() {
  static const std::vector<Binning> kBinnings = [] {
    std::vector<Binning> b;
    const std::vector<double> duration = {2, 4, 8, 16, 32, 64};
    const auto add = [&](EventKind k, const char* param, std::vector<double> edges) {
      b.push_back({k, param, false, std::move(edges)});
    };
    const auto cat = [&](EventKind k, const char* param) { b.push_back({k, param, true, {}}); };
    add(EventKind::kDetectionGap, "duration_frames", duration);
    add(EventKind::kIllumination, "duration_frames", duration);
    add(EventKind::kIllumination, "gain", {0.5, 0.8, 1.25, 2});
    add(EventKind::kMotionBlur, "duration_frames", duration);
    add(EventKind::kMotionBlur, "blur_px", {2, 5, 10, 20});
    add(EventKind::kSensorNoise, "duration_frames", duration);
    add(EventKind::kSensorNoise, "noise_sigma", {5, 10, 20, 40});
    add(EventKind::kZoom, "duration_frames", duration);
    add(EventKind::kZoom, "zoom_factor", {1.2, 1.4, 1.75, 2.5, 3.5, 5});
    cat(EventKind::kZoom, "zoom_direction");
    add(EventKind::kGimbalSlew, "duration_frames", duration);
    add(EventKind::kGimbalSlew, "max_rate_dps", {30, 45, 60, 90});
    add(EventKind::kOcclusion, "duration_frames", duration);
    cat(EventKind::kOcclusion, "by");
    add(EventKind::kOcclusion, "min_visibility", {0.1, 0.25, 0.4});
    add(EventKind::kOutOfView, "duration_frames", duration);
    add(EventKind::kOverlap, "duration_frames", duration);
    add(EventKind::kOverlap, "max_iou", {0.4, 0.5, 0.6, 0.7, 0.8});
    add(EventKind::kStop, "duration_frames", duration);
    cat(EventKind::kStop, "resumes");
    add(EventKind::kPlatformTurn, "duration_frames", duration);
    cat(EventKind::kPlatformTurn, "direction");
    add(EventKind::kPlatformTurn, "heading_change_deg", {45, 90, 180, 360});
    return b;
  }();
  return kBinnings;
}

Scorecard ComputeScorecard(const SequenceData& seq, const std::vector<EventRecord>& events,
                           const ScorecardOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("ScorecardOptions: " + error);
  ClearMatching matching;
  ComputeClear(seq, &matching);

  // Each entity's rows with their match, each tracker id's first frame and whether it was ever
  // matched.
  std::vector<Timeline> timelines(seq.num_gt_ids);
  std::vector<int> tracker_first_frame(seq.num_tracker_ids, 0);
  std::vector<char> tracker_matched(seq.num_tracker_ids, 0);
  for (size_t fi = 0; fi < seq.frames.size(); ++fi) {
    const FrameData& fr = seq.frames[fi];
    for (size_t i = 0; i < fr.gt_ids.size(); ++i) {
      const int t = matching.tracker_of_gt[fi][i];
      timelines[fr.gt_ids[i]].rows.push_back({fr.frame, t});
      if (t >= 0) tracker_matched[t] = 1;
    }
    for (int t : fr.tracker_ids)
      if (tracker_first_frame[t] == 0) tracker_first_frame[t] = fr.frame;
  }
  // CLEAR's id switch: a match to another tracker id than the entity's last match, any frames back.
  for (Timeline& tl : timelines) {
    int last = -1;
    for (const Entry& e : tl.rows) {
      if (e.tracker < 0) continue;
      if (last >= 0 && last != e.tracker) tl.switch_frames.push_back(e.frame);
      last = e.tracker;
    }
  }

  Scorecard card;
  card.look_back_frames = options.look_back_frames;
  card.look_ahead_frames = options.look_ahead_frames;
  for (const EventRecord& ev : events) {
    EventScore es;
    es.event = ev;
    const long long look_back_first = static_cast<long long>(ev.first_frame) - options.look_back_frames;
    const long long window_last = static_cast<long long>(ev.last_frame) + options.look_ahead_frames;
    es.window_first_frame = ev.first_frame;
    es.window_last_frame = ClampFrame(window_last);
    std::vector<int> concerned;  // relabelled gt ids
    if (ev.entities.empty()) {
      for (int g = 0; g < seq.num_gt_ids; ++g) {
        const auto& rows = timelines[g].rows;
        const size_t k = FirstAtOrAfter(rows, look_back_first);
        if (k < rows.size() && rows[k].frame <= window_last) concerned.push_back(g);
      }
    } else {
      for (int id : ev.entities) {
        const auto it = std::lower_bound(seq.gt_original_ids.begin(), seq.gt_original_ids.end(), id);
        if (it != seq.gt_original_ids.end() && *it == id)
          concerned.push_back(static_cast<int>(it - seq.gt_original_ids.begin()));
      }
    }
    for (int g : concerned) {
      es.entities.push_back(ScoreEntity(timelines[g], seq.gt_original_ids[g], ev, look_back_first,
                                        window_last, seq.tracker_original_ids));
      es.id_switches += es.entities.back().id_switches;
    }
    for (int t = 0; t < seq.num_tracker_ids; ++t) {
      const int f = tracker_first_frame[t];
      if (f < ev.first_frame || f > window_last) continue;
      ++es.new_tracks;
      if (!tracker_matched[t]) ++es.new_false_tracks;
    }
    card.events.push_back(std::move(es));
  }
  AggregateScorecard(&card);
  return card;
}

Scorecard ComputeScorecard(const SequenceInput& input, const std::vector<EventRecord>& events,
                           const ScorecardOptions& options) {
  const SequenceData seq =
      PrepareSequence(input.name, input.gt, input.tracks, input.gt_source, input.tracks_source);
  return ComputeScorecard(seq, events, options);
}

void AggregateScorecard(Scorecard* card) {
  card->by_kind.clear();
  card->bins.clear();
  std::map<int, OutcomeCounts> kinds;
  for (const EventScore& e : card->events) Add(e, &kinds[static_cast<int>(e.event.kind)]);
  for (const auto& [k, c] : kinds) card->by_kind.push_back({static_cast<EventKind>(k), c});

  for (const Binning& b : ScorecardBinnings()) {
    if (b.categorical) {
      std::map<std::string, OutcomeCounts> by_value;
      for (const EventScore& e : card->events) {
        if (e.event.kind != b.kind) continue;
        if (const auto v = CategoricalValue(e.event, b.param)) Add(e, &by_value[*v]);
      }
      for (const auto& [value, counts] : by_value) {
        ScorecardBin bin;
        bin.kind = b.kind;
        bin.param = b.param;
        bin.label = value;
        bin.categorical = true;
        bin.counts = counts;
        card->bins.push_back(bin);
      }
      continue;
    }
    std::map<size_t, OutcomeCounts> by_index;
    for (const EventScore& e : card->events) {
      if (e.event.kind != b.kind) continue;
      const auto v = NumericValue(e.event, b.param);
      if (!v) continue;
      const size_t index =
          static_cast<size_t>(std::upper_bound(b.edges.begin(), b.edges.end(), *v) - b.edges.begin());
      Add(e, &by_index[index]);
    }
    for (const auto& [index, counts] : by_index) {
      ScorecardBin bin = NumericBin(b, index);
      bin.counts = counts;
      card->bins.push_back(bin);
    }
  }
}

Scorecard CombineScorecards(const std::vector<const Scorecard*>& parts) {
  Scorecard card;
  for (size_t i = 0; i < parts.size(); ++i) {
    const Scorecard& p = *parts[i];
    if (i == 0) {
      card.look_back_frames = p.look_back_frames;
      card.look_ahead_frames = p.look_ahead_frames;
    } else if (p.look_back_frames != card.look_back_frames || p.look_ahead_frames != card.look_ahead_frames) {
      throw std::invalid_argument("CombineScorecards: the parts have different look-back or look-ahead windows");
    }
    card.events.insert(card.events.end(), p.events.begin(), p.events.end());
  }
  AggregateScorecard(&card);
  return card;
}

namespace {

nlohmann::json NumberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
nlohmann::json FrameOrNull(int f) { return f > 0 ? nlohmann::json(f) : nlohmann::json(); }

void CountsToJson(const OutcomeCounts& c, nlohmann::json* j) {
  (*j)["events"] = c.events;
  (*j)["entities"] = c.entities;
  (*j)["kept"] = c.kept;
  (*j)["switched"] = c.switched;
  (*j)["lost"] = c.lost;
  (*j)["no_before"] = c.no_before;
  (*j)["no_after"] = c.no_after;
  (*j)["judged"] = c.Judged();
  (*j)["kept_rate"] = NumberOrNull(c.KeptRate());
  (*j)["reacquired"] = c.reacquired;
  (*j)["mean_reacquire_delay_frames"] = NumberOrNull(c.MeanReacquireDelay());
  (*j)["id_switches"] = c.id_switches;
  (*j)["id_switches_before"] = c.id_switches_before;
  (*j)["new_false_tracks"] = c.new_false_tracks;
}

}  // namespace

nlohmann::json ScorecardToJson(const Scorecard& card) {
  nlohmann::json j;
  j["look_back_frames"] = card.look_back_frames;
  j["look_ahead_frames"] = card.look_ahead_frames;
  nlohmann::json events = nlohmann::json::array();
  for (const EventScore& e : card.events) {
    nlohmann::json je;
    je["kind"] = ToString(e.event.kind);
    je["first_frame"] = e.event.first_frame;
    je["last_frame"] = e.event.last_frame;
    je["entities"] = e.event.entities;
    nlohmann::json params = nlohmann::json::object();
    for (const auto& [k, v] : e.event.params) params[k] = v;
    je["params"] = params;
    je["window"] = {e.window_first_frame, e.window_last_frame};
    je["new_tracks"] = e.new_tracks;
    je["new_false_tracks"] = e.new_false_tracks;
    je["id_switches"] = e.id_switches;
    nlohmann::json outcomes = nlohmann::json::array();
    for (const EntityOutcome& o : e.entities) {
      nlohmann::json jo;
      jo["gt_id"] = o.gt_id;
      jo["outcome"] = ToString(o.outcome);
      jo["before_frame"] = FrameOrNull(o.before_frame);
      jo["before_track"] = o.before_frame > 0 ? nlohmann::json(o.before_track) : nlohmann::json();
      jo["after_frame"] = FrameOrNull(o.after_frame);
      jo["after_track"] = o.after_frame > 0 ? nlohmann::json(o.after_track) : nlohmann::json();
      jo["reacquire_delay_frames"] =
          o.reacquire_delay_frames >= 0 ? nlohmann::json(o.reacquire_delay_frames) : nlohmann::json();
      jo["event_frames_present"] = o.event_frames_present;
      jo["event_frames_tracked"] = o.event_frames_tracked;
      jo["id_switches"] = o.id_switches;
      jo["id_switches_before"] = o.id_switches_before;
      outcomes.push_back(jo);
    }
    je["outcomes"] = outcomes;
    events.push_back(je);
  }
  j["events"] = events;
  nlohmann::json kinds = nlohmann::json::object();
  for (const auto& [kind, counts] : card.by_kind) {
    nlohmann::json jc;
    CountsToJson(counts, &jc);
    kinds[ToString(kind)] = jc;
  }
  j["by_kind"] = kinds;
  nlohmann::json bins = nlohmann::json::array();
  for (const ScorecardBin& b : card.bins) {
    nlohmann::json jb;
    jb["kind"] = ToString(b.kind);
    jb["param"] = b.param;
    jb["bin"] = b.label;
    if (b.categorical) {
      jb["value"] = b.label;
    } else {
      jb["lo"] = NumberOrNull(b.lo);
      jb["hi"] = NumberOrNull(b.hi);
    }
    CountsToJson(b.counts, &jb);
    bins.push_back(jb);
  }
  j["bins"] = bins;
  return j;
}

namespace {

std::string Percent(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", 100.0 * v);
  return buf;
}

std::string Decimal(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string FrameTrack(int frame, int track) {
  if (frame <= 0) return "-";
  return std::to_string(frame) + ":" + std::to_string(track);
}

}  // namespace

void PrintScorecard(std::ostream& out, const Scorecard& card) {
  char buf[512];
  out << "per-event scorecard (look-back " << card.look_back_frames << ", look-ahead "
      << card.look_ahead_frames << " frames; before/after as frame:track)\n";
  std::snprintf(buf, sizeof buf, "%-14s %-13s %6s %-9s %10s %10s %5s %7s %4s %5s %5s\n", "event",
                "frames", "entity", "outcome", "before", "after", "delay", "tracked", "IDSW", "IDSWb",
                "false");
  out << buf;
  for (const EventScore& e : card.events) {
    const std::string frames = std::to_string(e.event.first_frame) + "-" + std::to_string(e.event.last_frame);
    if (e.entities.empty()) {
      std::snprintf(buf, sizeof buf, "%-14s %-13s %6s %-9s %10s %10s %5s %7s %4s %5s %5d\n",
                    ToString(e.event.kind), frames.c_str(), "-", "-", "-", "-", "-", "-", "-", "-",
                    e.new_false_tracks);
      out << buf;
      continue;
    }
    for (size_t i = 0; i < e.entities.size(); ++i) {
      const EntityOutcome& o = e.entities[i];
      const std::string tracked =
          std::to_string(o.event_frames_tracked) + "/" + std::to_string(o.event_frames_present);
      const std::string delay = o.reacquire_delay_frames >= 0 ? std::to_string(o.reacquire_delay_frames) : "-";
      const std::string false_tracks = i == 0 ? std::to_string(e.new_false_tracks) : "";
      std::snprintf(buf, sizeof buf, "%-14s %-13s %6d %-9s %10s %10s %5s %7s %4d %5d %5s\n",
                    ToString(e.event.kind), frames.c_str(), o.gt_id, ToString(o.outcome),
                    FrameTrack(o.before_frame, o.before_track).c_str(),
                    FrameTrack(o.after_frame, o.after_track).c_str(), delay.c_str(), tracked.c_str(),
                    o.id_switches, o.id_switches_before, false_tracks.c_str());
      out << buf;
    }
  }
  out << '\n';
  const char* head = "%-14s %-18s %-17s %6s %8s %5s %8s %5s %9s %8s %6s %6s %5s %5s %6s\n";
  const char* row = "%-14s %-18s %-17s %6ld %8ld %5ld %8ld %5ld %9ld %8ld %6s %6s %5ld %5ld %6ld\n";
  std::snprintf(buf, sizeof buf, head, "kind", "param", "bin", "events", "entities", "kept", "switched",
                "lost", "no_before", "no_after", "kept%", "delay", "IDSW", "IDSWb", "false");
  out << buf;
  for (const auto& [kind, c] : card.by_kind) {
    std::snprintf(buf, sizeof buf, row, ToString(kind), "(all)", "", c.events, c.entities, c.kept, c.switched,
                  c.lost, c.no_before, c.no_after, Percent(c.KeptRate()).c_str(),
                  Decimal(c.MeanReacquireDelay()).c_str(), c.id_switches, c.id_switches_before,
                  c.new_false_tracks);
    out << buf;
  }
  for (const ScorecardBin& b : card.bins) {
    const OutcomeCounts& c = b.counts;
    std::snprintf(buf, sizeof buf, row, ToString(b.kind), b.param.c_str(), b.label.c_str(), c.events,
                  c.entities, c.kept, c.switched, c.lost, c.no_before, c.no_after,
                  Percent(c.KeptRate()).c_str(), Decimal(c.MeanReacquireDelay()).c_str(), c.id_switches,
                  c.id_switches_before, c.new_false_tracks);
    out << buf;
  }
}

}  // namespace skytrack::eval
