#include "sim/flight/commands.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"

namespace skytrack::sim::flight {
namespace {

const char* const kStates[] = {"waiting", "locked", "holding", "searching"};

double ParseNumber(const std::string& path, int line, const char* field, const std::string& text) {
  const std::string t = Trim(text);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || errno == ERANGE || !std::isfinite(v))
    throw InputError({path, line, 0}, field, t, "must be a finite number");
  return v;
}

}  // namespace

std::string CommandsHeader() {
  return "frame,t_s,state,track_id,aim_east_m,aim_north_m,aim_up_m,hfov_deg";
}

std::string FormatCommands(const std::vector<CommandRow>& rows) {
  std::ostringstream out;
  out << CommandsHeader() << '\n';
  for (const CommandRow& r : rows) {
    out << r.frame << ',' << FormatNumber(r.t_s) << ',' << r.state << ',' << r.track_id;
    if (r.command.aim_W)
      for (int i = 0; i < 3; ++i) out << ',' << FormatNumber((*r.command.aim_W)[i]);
    else
      out << ",,,";
    out << ',';
    if (r.command.hfov_deg) out << FormatNumber(*r.command.hfov_deg);
    out << '\n';
  }
  return out.str();
}

void WriteCommands(const std::string& path, const std::vector<CommandRow>& rows) {
  WriteFileAtomically(path, FormatCommands(rows));
}

std::vector<CommandRow> ReadCommands(const std::string& path) {
  CheckReadableFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open for reading");
  std::string line;
  if (!std::getline(in, line)) throw InputError({path, 1, 0}, "header", "", "file is empty");
  if (Trim(line) != CommandsHeader())
    throw InputError({path, 1, 0}, "header", Trim(line), "expected columns " + CommandsHeader());
  std::vector<CommandRow> rows;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (Trim(line).empty()) continue;
    const std::vector<std::string> f = SplitFields(line, ',');
    if (f.size() != 8)
      throw InputError({path, n, 0}, "columns", std::to_string(f.size()), "expected 8 columns");
    CommandRow r;
    const double frame = ParseNumber(path, n, "frame", f[0]);
    if (frame != std::floor(frame) || frame != double(rows.size() + 1))
      throw InputError({path, n, 0}, "frame", Trim(f[0]),
                       "must be " + std::to_string(rows.size() + 1) + " (one row per frame, in order)");
    r.frame = int(frame);
    r.t_s = ParseNumber(path, n, "t_s", f[1]);
    r.state = Trim(f[2]);
    bool known = false;
    for (const char* s : kStates) known = known || r.state == s;
    if (!known)
      throw InputError({path, n, 0}, "state", r.state,
                       "must be one of waiting, locked, holding, searching");
    const double id = ParseNumber(path, n, "track_id", f[3]);
    if (id != std::floor(id) || id < 0 || id > 2e9)
      throw InputError({path, n, 0}, "track_id", Trim(f[3]), "must be an integer >= 0");
    r.track_id = int(id);
    const bool e = Trim(f[4]).empty(), no = Trim(f[5]).empty(), u = Trim(f[6]).empty();
    if (!(e && no && u)) {
      if (e || no || u)
        throw InputError({path, n, 0}, "aim", Trim(f[4]) + "," + Trim(f[5]) + "," + Trim(f[6]),
                         "give all three of aim_east_m, aim_north_m, aim_up_m or none");
      r.command.aim_W = Eigen::Vector3d(ParseNumber(path, n, "aim_east_m", f[4]),
                                        ParseNumber(path, n, "aim_north_m", f[5]),
                                        ParseNumber(path, n, "aim_up_m", f[6]));
    }
    if (!Trim(f[7]).empty()) {
      const double h = ParseNumber(path, n, "hfov_deg", f[7]);
      if (!(h > 0 && h < 180)) throw InputError({path, n, 0}, "hfov_deg", Trim(f[7]), "must be in (0, 180)");
      r.command.hfov_deg = h;
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace skytrack::sim::flight
