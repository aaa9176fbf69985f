#include "learn/market.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/mot_io.h"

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

std::vector<int> EvenlySpread(int n, int k) {
  std::vector<int> at;
  for (int i = 0; i < k; ++i)
    at.push_back(k == 1 ? n / 2 : static_cast<int>(std::lround(double(i) * (n - 1) / (k - 1))));
  return at;
}

void WriteChipJpeg(const std::string& path, const cv::Mat& chip) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".jpg", chip, bytes, {cv::IMWRITE_JPEG_QUALITY, kChipJpegQuality}))
    throw InputError(path, "cannot encode the chip as JPEG");
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    out.flush();
    if (!out) throw InputError(tmp, "cannot write");
  }
  fs::rename(tmp, path);
}

void WriteFrameColours(const std::string& dir, std::vector<FrameColour> rows) {
  std::sort(rows.begin(), rows.end(), [](const FrameColour& a, const FrameColour& b) { return a.file < b.file; });
  const fs::path path = fs::path(dir) / kFrameColourFile, tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << "file,b,g,r\n";
    char line[64];
    for (const FrameColour& r : rows) {
      std::snprintf(line, sizeof line, ",%.3f,%.3f,%.3f\n", r.bgr[0], r.bgr[1], r.bgr[2]);
      out << r.file << line;
    }
    out.flush();
    if (!out) throw InputError(tmp.string(), "cannot write");
  }
  fs::rename(tmp, path);
}

std::map<std::string, cv::Scalar> ReadFrameColours(const std::string& dir) {
  std::map<std::string, cv::Scalar> out;
  const fs::path path = fs::path(dir) / kFrameColourFile;
  if (!fs::exists(path)) return out;
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot read");
  std::string line;
  int n = 0;
  const char* names[] = {"b", "g", "r"};
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1) {
      if (line != "file,b,g,r") throw InputError({path.string(), n, 0}, "header", line, "must be file,b,g,r");
      continue;
    }
    if (line.empty()) continue;
    const std::vector<std::string> f = SplitFields(line, ',');
    if (f.size() != 4) throw InputError({path.string(), n, 0}, "row", line, "must have 4 fields: file,b,g,r");
    cv::Scalar bgr;
    for (int c = 0; c < 3; ++c) {
      char* end = nullptr;
      const double v = std::strtod(f[size_t(c + 1)].c_str(), &end);
      if (f[size_t(c + 1)].empty() || *end != 0 || !std::isfinite(v) || v < 0 || v > 255)
        throw InputError({path.string(), n, c + 2}, names[c], f[size_t(c + 1)], "must be a number in [0, 255]");
      bgr[c] = v;
    }
    if (!out.emplace(f[0], bgr).second)
      throw InputError({path.string(), n, 1}, "file", f[0], "must not repeat an earlier row's file");
  }
  return out;
}

}  // namespace skytrack::learn
