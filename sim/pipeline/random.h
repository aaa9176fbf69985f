#pragma once
// Draws from the run's seeded generator with explicitly defined algorithms (not the
// implementation-defined std distributions), so outputs are the same with any standard library.
#include <cstdint>
#include <random>

namespace skytrack::sim::pipeline {

using Rng = std::mt19937_64;

// Uniform in [0, 1) from the top 53 bits of one draw.
double Uniform01(Rng& rng);
// Standard normal by Box-Muller; always consumes exactly two draws.
double StandardNormal(Rng& rng);
// Poisson(lambda): Knuth's product method for lambda <= 30, else the rounded normal
// approximation (never negative).
int Poisson(Rng& rng, double lambda);

}  // namespace skytrack::sim::pipeline
