#pragma once
// The DeepEKF training sequences (`skytrack dataset tracklets`, docs/tracklets.md), one header
// for all of it. No torch here. Each part has its own header and file:
//   tracklets_format.h                        the files on disk, Split
//   tracklets_dataset.h, tracklets_dataset.cc the writer (local or sharded: plan, shards, merge)
//   tracklets_io.h, tracklets_io.cc           the reader (TrackletDataset, TrackletSequence)
//   tracklet_sampler.h, tracklet_sampler.cc   the sub-sequence sampler (DrawSamples)
#include "learn/tracklet_sampler.h"
#include "learn/tracklets_dataset.h"
#include "learn/tracklets_format.h"
#include "learn/tracklets_io.h"
