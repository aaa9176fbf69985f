// libFuzzer target: the MOTChallenge readers of core/mot_io. The first byte picks the reader
// (0 gt, 1 det, 2 tracks, 3 seqinfo.ini, 4 metadata.csv, modulo 5); the rest is the file.
// Any input must end in rows or an InputError, quickly.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.h"
#include "core/mot_io.h"

namespace {

// The path readers: a per-process scratch file, rewritten for each input.
std::string Scratch(const std::string& text) {
  static const std::string path = [] {
    const char* tmp = std::getenv("TMPDIR");
    return std::string(tmp && *tmp ? tmp : "/tmp") + "/skytrack_fuzz_mot_io_" +
           std::to_string(getpid());
  }();
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace skytrack;
  if (size == 0) return 0;
  const int reader = data[0] % 5;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    std::istringstream in(text);
    switch (reader) {
      case 0:
        ParseGroundTruth(in, "gt.txt");
        break;
      case 1:
        ParseDetections(in, "det.txt");
        break;
      case 2:
        ParseTracks(in, "tracks.txt");
        break;
      case 3:
        ReadSequenceInfo(Scratch(text));
        break;
      default:
        ReadMetadata(Scratch(text));
        break;
    }
  } catch (const InputError&) {
  }
  return 0;
}
