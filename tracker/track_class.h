#pragma once
// The class written with each track row (column 8 of tracks/NAME.txt, where TrackEval reads it).
#include <vector>

#include "core/types.h"

namespace skytrack::tracker {

// Gives every row of each track (rows with the same id) the track's class: the class that most
// of its rows made from a detection carry (the detection's class, det.txt column 8; rows of
// predicted boxes carry none, -1); a tie goes to the smaller class number. A track without any
// classed row keeps -1 on every row. The whole track is labelled at once (offline), so a track
// never changes class part-way. Order of the rows is kept.
void LabelTrackClasses(std::vector<TrackBox>* rows);

}  // namespace skytrack::tracker
