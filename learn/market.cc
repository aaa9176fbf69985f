#include "learn/market.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <regex>

#include "core/error.h"

namespace skytrack::learn {
namespace fs = std::filesystem;

std::string FormatMarketName(const MarketName& n) {
  char buf[96];
  if (n.identity < 0)
    std::snprintf(buf, sizeof buf, "-1_c%ds%d_%06d_%02d.jpg", n.camera, n.sequence, n.frame, n.box);
  else
    std::snprintf(buf, sizeof buf, "%04d_c%ds%d_%06d_%02d.jpg", n.identity, n.camera, n.sequence,
                  n.frame, n.box);
  return buf;
}

bool ParseMarketName(const std::string& file_name, MarketName* out) {
  static const std::regex re(R"(^(-1|\d{4,})_c(\d+)s(\d+)_(\d{6,})_(\d{2,})\.(jpg|jpeg|png)$)",
                             std::regex::icase);
  std::smatch m;
  if (!std::regex_match(file_name, m, re)) return false;
  try {
    MarketName n;
    n.identity = std::stoi(m[1]);
    n.camera = std::stoi(m[2]);
    n.sequence = std::stoi(m[3]);
    n.frame = std::stoi(m[4]);
    n.box = std::stoi(m[5]);
    if (n.camera < 1 || n.sequence < 1) return false;
    *out = n;
    return true;
  } catch (const std::exception&) {  // a number past int
    return false;
  }
}

std::vector<MarketImage> ReadMarketSplit(const std::string& dir, const std::string& split) {
  const fs::path folder = fs::path(dir) / split;
  if (!fs::is_directory(folder))
    throw InputError(folder.string(), "not a folder (expected the Market-1501 layout: " +
                                          std::string(kTrainDir) + "/, " + kGalleryDir + "/, " +
                                          kQueryDir + "/)");
  std::vector<MarketImage> out;
  for (const auto& e : fs::directory_iterator(folder)) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".jpg" && ext != ".jpeg" && ext != ".png") continue;
    MarketImage im;
    im.path = e.path().string();
    if (!ParseMarketName(e.path().filename().string(), &im.name))
      throw InputError(im.path, "file name not in the Market-1501 form PPPP_cCsS_FFFFFF_DD.jpg");
    out.push_back(std::move(im));
  }
  std::sort(out.begin(), out.end(),
            [](const MarketImage& a, const MarketImage& b) { return a.path < b.path; });
  return out;
}

}  // namespace skytrack::learn
