#pragma once
// Sweeps over a scenario family (docs/sweeps.md): plan -> samples -> merge, each step through
// files of the sweep folder so that any step can run anywhere (a local worker process today, a
// Slurm array task later) and an interrupted sweep resumes:
//
//   DIR/plan.json              the expanded plan: one entry per sample, its parameter values and
//                              the resolved scenario it runs (written whole, before any sample)
//   DIR/samples/K/run/         the sample's run folder (as `skytrack run` writes it; without the
//                              frame images unless kept)
//   DIR/samples/K/result.json  written whole (temporary file + rename) when sample K ends: its
//                              scores, or its error; a result counts only if its key matches
//                              the plan entry's (the hash of what the sample runs)
//   DIR/samples/K/log.txt      the worker's stdout and stderr
//   DIR/summary.json, DIR/summary.csv, DIR/samples.csv   the merge
//   DIR/search.json            breaking points (--search)
//
// The steps, one header each: plan.h (the plan), sample_task.h (one sample), workers.h (local
// worker processes), merge.h (summary.json, the CSV files), breaking_points.h (--search).
#include "experiment/breaking_points.h"
#include "experiment/merge.h"
#include "experiment/plan.h"
#include "experiment/sample_task.h"
#include "experiment/workers.h"
