#pragma once
// Several scenario seeds per comparison (`skytrack run --seeds`, `skytrack regress --seeds`):
// one scenario and one seed cannot rank configurations, so each score is reported as the mean
// over the seeds with a 95 % interval of that mean. A seed is a new draw of everything random in
// the run: the detector's noise and misses, the clutter, and the scenario's random parts
// (docs/scenarios.md, `seed`). docs/cli.md "run --seeds" and docs/outputs.md "Seeds folder".
#include <cstdint>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/experiment.h"
#include "scenario/scenario.h"

namespace skytrack::experiment {

// "1-10", "1,3,5", "1-3,7": comma-separated seeds or inclusive ranges A-B (A <= B), each an
// integer in [0, 2^63 - 1], at most kMaxSeeds in all, no seed twice; kept in the order given.
// Anything else throws InputError naming `field` (e.g. "--seeds"), the value and the rule.
inline constexpr size_t kMaxSeeds = 1000;
std::vector<uint64_t> ParseSeeds(const std::string& text, const std::string& field = "--seeds");
// The canonical text of a list ("1-5,9"), as ParseSeeds reads it back.
std::string SeedsToString(const std::vector<uint64_t>& seeds);

// The mean of n values with the half-width of its 95 % interval, t(0.975, n - 1) * sd / sqrt(n)
// (Student's t; sd with n - 1). With n = 1 there is no interval: ci95 = sd = 0.
struct SeedStats {
  int n = 0;
  double mean = 0, sd = 0, ci95 = 0, min = 0, max = 0;
};
SeedStats Summarise(const std::vector<double>& values);
// t(0.975, df) for df >= 1 (tabulated to 30, then linear in 1 / df through 40, 60, 120, inf).
double StudentT975(int df);

// The scores compared and summarised per seed: RegressionMetrics(), then IDSW (lower is
// better, never a regression metric) and, closed loop, the time on target.
const std::vector<std::string>& SeedMetrics();

struct SeedRunReport {
  std::string scenario_name;
  int frames = 0, width_px = 0, height_px = 0;
  std::vector<uint64_t> seeds;
  std::vector<RunReport> runs;          // one per seed, in the order of `seeds`
  std::vector<std::string> configurations;
  // values[configuration][metric]: one value per seed (SeedMetrics() that the runs have).
  std::map<std::string, std::map<std::string, std::vector<double>>> values;
};

// Runs `scenario` once per seed (RunScenario with options.seed = that seed) into
// OUT/seeds/SEED/ (each a complete run folder), then writes OUT/scores.json (per configuration
// and metric the seeds' values, mean, sd, ci95, min, max), OUT/timings.json and last
// OUT/run.json (kind "seeds": the seeds and each seed's folder). options.seed must be unset.
SeedRunReport RunSeeds(const scenario::Scenario& scenario, const RunOptions& options,
                       const std::vector<uint64_t>& seeds, const std::string& out_dir);
// The values of each configuration and metric of runs already made (one RunReport per seed).
void CollectSeedValues(SeedRunReport* report);

// OUT/scores.json of a seeds run: {"scenario", "frames", "width_px", "height_px", "seeds",
// "configurations": {NAME: {METRIC: {"mean", "ci95", "sd", "min", "max", "values"}}}}.
nlohmann::json SeedScoresToJson(const SeedRunReport& report);
nlohmann::json SeedStatsToJson(const SeedStats& s, const std::vector<double>& values);

// A row per configuration: each score as mean +- ci95 over the seeds.
void PrintSeedTable(std::ostream& out, const SeedRunReport& report);

}  // namespace skytrack::experiment
