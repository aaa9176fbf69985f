// skytrack export SEQ --out FILE.ts [--crf N]
// skytrack import FILE --out SEQ [--klv FILE.klv]
// STANAG 4609 in and out (media/stanag4609.h, docs/stanag4609.md).
#include <iostream>
#include <memory>
#include <string>

#include "app/commands.h"
#include "media/stanag4609.h"

namespace skytrack::app {

void AddMediaCommands(CLI::App& app) {
  struct ExportArgs {
    std::string seq, out;
    int crf = 18;
  };
  auto e = std::make_shared<ExportArgs>();
  CLI::App* ex = app.add_subcommand(
      "export",
      "Write a sequence directory as a STANAG 4609 MPEG transport stream: H.264 video at the "
      "sequence's frame rate and a synchronous KLV stream of MISB ST 0601 packets, one per frame "
      "with the frame's time stamp (docs/stanag4609.md).");
  ex->add_option("sequence", e->seq, "sequence directory (with img1/ frames)")->required();
  ex->add_option("--out", e->out, "the .ts file to write")->required();
  ex->add_option("--crf", e->crf, "H.264 constant rate factor, 0 (lossless) .. 51 (default 18)")
      ->check(CLI::Range(0, 51));
  ex->callback([e] {
    media::ExportOptions o;
    o.crf = e->crf;
    const media::ExportSummary s = media::ExportSequence(e->seq, e->out, o);
    std::cout << "wrote " << e->out << ": " << s.frames << " frames (" << s.video_codec << "), "
              << s.klv_packets << " KLV packets" << (s.klv_packets ? " (" + s.klv_codec + ")" : "")
              << "\n";
  });

  struct ImportArgs {
    std::string in, out, klv;
  };
  auto i = std::make_shared<ImportArgs>();
  CLI::App* im = app.add_subcommand(
      "import",
      "Turn a STANAG 4609 file (or an MP4 and a raw KLV file) into a sequence directory: img1/ "
      "frames, seqinfo.ini and metadata.csv from the MISB ST 0601 KLV (the nearest packet per "
      "frame); no gt/ (docs/stanag4609.md).");
  im->add_option("file", i->in, "the .ts (or .mp4, with --klv) to read")->required();
  im->add_option("--out", i->out, "the sequence directory to write (created if needed)")->required();
  im->add_option("--klv", i->klv, "raw concatenated ST 0601 packets, matched by their time stamps");
  im->callback([i] {
    const media::ImportSummary s = media::ImportFile(i->in, i->out, i->klv);
    std::cout << "wrote " << i->out << ": " << s.frames << " frames at " << s.frame_rate_hz
              << " frames/s, " << s.klv_packets << " KLV packets (" << s.klv_corrupt
              << " corrupt, skipped), " << s.frames_without_metadata << " frames without metadata\n";
  });
}

}  // namespace skytrack::app
