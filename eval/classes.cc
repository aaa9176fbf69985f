#include "eval/classes.h"

#include <map>
#include <set>

namespace skytrack::eval {

std::string ClassName(int class_id) {
  switch (class_id) {
    case 1: return "pedestrian";
    case 2: return "person_on_vehicle";
    case 3: return "car";
    default: return "class_" + std::to_string(class_id);
  }
}

PerClassMetrics EvaluateClasses(const SequenceInput& input) {
  PerClassMetrics out;
  std::set<int> classes;
  long classed = 0;
  for (const TrackBox& t : input.tracks) {
    if (t.class_id >= 1) {
      classes.insert(t.class_id);
      ++classed;
    } else {
      ++out.unclassified_tracker_rows;
    }
  }
  out.tracks_have_classes = input.tracks.empty() || classed > 0;
  if (!out.tracks_have_classes) return out;
  for (const GroundTruthBox& g : input.gt)
    if (g.consider) classes.insert(g.class_id);
  for (int c : classes) {
    SequenceInput in;
    in.name = input.name + "/" + ClassName(c);
    in.gt_source = input.gt_source;
    in.tracks_source = input.tracks_source;
    for (const GroundTruthBox& g : input.gt)
      if (g.class_id == c || !g.consider) in.gt.push_back(g);
    for (const TrackBox& t : input.tracks)
      if (t.class_id == c) in.tracks.push_back(t);
    out.classes.push_back({c, ClassName(c), EvaluateSequence(in)});
  }
  return out;
}

PerClassMetrics CombineClasses(const std::vector<const PerClassMetrics*>& parts, const std::string& name) {
  PerClassMetrics out;
  out.tracks_have_classes = true;
  for (const PerClassMetrics* p : parts) {
    out.tracks_have_classes = out.tracks_have_classes && p->tracks_have_classes;
    out.unclassified_tracker_rows += p->unclassified_tracker_rows;
  }
  if (!out.tracks_have_classes) return out;
  std::map<int, std::vector<SequenceMetrics>> by_class;
  for (const PerClassMetrics* p : parts)
    for (const ClassMetrics& c : p->classes) by_class[c.class_id].push_back(c.metrics);
  for (const auto& [c, metrics] : by_class)
    out.classes.push_back({c, ClassName(c), CombineSequences(metrics, name + "/" + ClassName(c))});
  return out;
}

nlohmann::json PerClassToJson(const PerClassMetrics& m) {
  nlohmann::json j;
  j["tracks_have_classes"] = m.tracks_have_classes;
  j["unclassified_tracker_rows"] = m.unclassified_tracker_rows;
  nlohmann::json classes = nlohmann::json::object();
  for (const ClassMetrics& c : m.classes) {
    nlohmann::json jc = MetricsToJson(c.metrics);
    jc["class_id"] = c.class_id;
    classes[c.class_name] = jc;
  }
  j["classes"] = classes;
  return j;
}

}  // namespace skytrack::eval
