#pragma once
// The merge of a sweep's results (docs/sweeps.md "summary.json"): per configuration the mean,
// spread and range of every numeric score over the ok samples, overall and per parameter bin.
#include <iosfwd>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "experiment/plan.h"

namespace skytrack::experiment {

inline constexpr const char* kSummaryFile = "summary.json";
inline constexpr const char* kSummaryCsvFile = "summary.csv";
inline constexpr const char* kSamplesCsvFile = "samples.csv";

// Every numeric field of a configuration's scores, nested keys joined by '.', arrays left out
// ("HOTA", "IDSW", "scorecard.kinds.detection_gap.identity_kept").
std::map<std::string, double> NumericFields(const nlohmann::json& metrics);

// The summary of every result in DIR (docs/sweeps.md "summary.json"): counts, failed samples
// with their errors, missing ones, and per configuration the mean, standard deviation (n - 1),
// min and max of every numeric field over the ok samples, overall and per parameter bin.
nlohmann::json MergeSweep(const std::string& dir, const Plan& plan);
// Writes summary.json, summary.csv and samples.csv into DIR (each whole).
void WriteMerge(const std::string& dir, const Plan& plan, const nlohmann::json& summary);
// The table: a row per configuration (mean ± sd of HOTA, IDF1, MOTA, IDSW, EAO oUID), then per
// parameter a table of `bin_metric`'s mean per bin and configuration.
void PrintSummary(std::ostream& out, const nlohmann::json& summary, const std::string& bin_metric);

}  // namespace skytrack::experiment
