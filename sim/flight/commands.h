#pragma once
// commands.csv: the sensor commands of a closed-loop run, one row per frame (docs/closed_loop.md
// "commands.csv"), and its reader, so that the same commands replayed open loop
// (`skytrack simulate --commands FILE`) reproduce the run's frames byte for byte.
//
//   frame,t_s,state,track_id,aim_east_m,aim_north_m,aim_up_m,hfov_deg
//
// Row `frame` is the command the controller issued after seeing that frame; it drives the step
// to frame + kCommandLatencyFrames (one frame to process it while the next renders, one for the
// step itself; the last rows are never applied, the first frames step without a command). state: the controller's state after the frame
// (waiting, locked, holding, searching); track_id: the designated track (0: none). An empty aim or
// hfov field is no command for that part (the gimbal holds its aim point, the zoom its field of
// view). Numbers in the shortest form that reads back to the same double.
#include <string>
#include <vector>

#include "sim/flight/flight.h"

namespace skytrack::sim::flight {

// The command issued after frame k drives the step to frame k + 2.
inline constexpr int kCommandLatencyFrames = 2;

struct CommandRow {
  int frame = 0;
  double t_s = 0;
  std::string state;
  int track_id = 0;
  SensorCommand command;
};

std::string CommandsHeader();
std::string FormatCommands(const std::vector<CommandRow>& rows);
void WriteCommands(const std::string& path, const std::vector<CommandRow>& rows);
// Strict: the header, 8 columns, frames 1, 2, ... in order, finite numbers (aim all three or
// none), hfov in (0, 180), state one of the four. InputError "FILE:LINE: error: FIELD: VALUE:
// RULE" otherwise.
std::vector<CommandRow> ReadCommands(const std::string& path);

}  // namespace skytrack::sim::flight
