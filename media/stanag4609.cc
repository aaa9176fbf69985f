#include "media/stanag4609.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "geometry/misb0601.h"

namespace skytrack::media {
namespace fs = std::filesystem;
namespace {

std::string AvError(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

void Check(int code, const std::string& file, const std::string& what) {
  if (code < 0) throw InputError(file, what + ": " + AvError(code));
}

struct FormatOut {
  AVFormatContext* ctx = nullptr;
  ~FormatOut() {
    if (ctx) {
      if (ctx->pb && !(ctx->oformat->flags & AVFMT_NOFILE)) avio_closep(&ctx->pb);
      avformat_free_context(ctx);
    }
  }
};
struct FormatIn {
  AVFormatContext* ctx = nullptr;
  ~FormatIn() {
    if (ctx) avformat_close_input(&ctx);
  }
};
struct Codec {
  AVCodecContext* ctx = nullptr;
  ~Codec() {
    if (ctx) avcodec_free_context(&ctx);
  }
};
struct Frame {
  AVFrame* f = av_frame_alloc();
  ~Frame() { av_frame_free(&f); }
};
struct Packet {
  AVPacket* p = av_packet_alloc();
  ~Packet() { av_packet_free(&p); }
};

// The frame rate as a rational (25, 30000/1001, 7.5 -> 15/2).
AVRational FrameRate(double hz) { return av_d2q(hz, 100000); }

// Drains the encoder's packets into the muxer.
void WriteEncoded(AVCodecContext* enc, AVFormatContext* oc, AVStream* st, AVPacket* pkt,
                  const std::string& file) {
  for (;;) {
    const int r = avcodec_receive_packet(enc, pkt);
    if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return;
    Check(r, file, "H.264 encoder");
    av_packet_rescale_ts(pkt, enc->time_base, st->time_base);
    pkt->stream_index = st->index;
    Check(av_interleaved_write_frame(oc, pkt), file, "writing video");
  }
}

}  // namespace

ExportSummary ExportSequence(const std::string& sequence_dir, const std::string& out_file,
                             const ExportOptions& options) {
  av_log_set_level(AV_LOG_ERROR);  // no encoder statistics on stderr
  const fs::path seq(sequence_dir);
  const SequenceInfo info = ReadSequenceInfo((seq / "seqinfo.ini").string());
  const fs::path img = seq / info.image_dir;
  std::error_code ec;
  if (!fs::is_directory(img, ec))
    throw InputError(img.string(), "the sequence has no frame images (export needs them)");
  if (info.image_width_px % 2 || info.image_height_px % 2)
    throw InputError((seq / "seqinfo.ini").string(),
                     "image size " + std::to_string(info.image_width_px) + "x" +
                         std::to_string(info.image_height_px) +
                         ": H.264 in yuv420p needs an even width and height");
  std::vector<FrameMetadata> md;
  if (fs::exists(seq / "metadata.csv", ec)) md = ReadMetadata((seq / "metadata.csv").string());

  const AVRational rate = FrameRate(info.frame_rate_hz);
  const AVRational tb = av_inv_q(rate);
  const std::string tmp = out_file + ".tmp";
  ExportSummary summary;
  {
    FormatOut out;
    Check(avformat_alloc_output_context2(&out.ctx, nullptr, "mpegts", tmp.c_str()), out_file,
          "cannot make an MPEG-TS muxer");
    const AVCodec* h264 = avcodec_find_encoder_by_name("libx264");
    if (!h264) h264 = avcodec_find_encoder(AV_CODEC_ID_H264);
    if (!h264) throw std::runtime_error("FFmpeg has no H.264 encoder");
    summary.video_codec = h264->name;
    AVStream* vs = avformat_new_stream(out.ctx, nullptr);
    Codec enc;
    enc.ctx = avcodec_alloc_context3(h264);
    enc.ctx->width = info.image_width_px;
    enc.ctx->height = info.image_height_px;
    enc.ctx->pix_fmt = AV_PIX_FMT_YUV420P;
    enc.ctx->time_base = tb;
    enc.ctx->framerate = rate;
    enc.ctx->gop_size = std::max(1, int(std::lround(info.frame_rate_hz)));
    enc.ctx->max_b_frames = 0;  // presentation order = decoding order: KLV and video PTS agree
    enc.ctx->thread_count = 1;  // the same file byte for byte
    if (out.ctx->oformat->flags & AVFMT_GLOBALHEADER) enc.ctx->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    AVDictionary* opts = nullptr;
    av_dict_set(&opts, "preset", options.preset.c_str(), 0);
    av_dict_set(&opts, "crf", std::to_string(options.crf).c_str(), 0);
    const int opened = avcodec_open2(enc.ctx, h264, &opts);
    av_dict_free(&opts);
    Check(opened, out_file, "cannot open the H.264 encoder");
    Check(avcodec_parameters_from_context(vs->codecpar, enc.ctx), out_file, "video parameters");
    vs->time_base = tb;

    AVStream* ks = nullptr;
    if (!md.empty()) {
      ks = avformat_new_stream(out.ctx, nullptr);
      ks->codecpar->codec_type = AVMEDIA_TYPE_DATA;
      ks->codecpar->codec_id = AV_CODEC_ID_SMPTE_KLV;
      ks->codecpar->profile = FF_PROFILE_KLVA_SYNC;  // synchronous: stream_type 0x15
      ks->time_base = tb;
      summary.klv_codec = "smpte_klv (synchronous)";
    }
    Check(avio_open(&out.ctx->pb, tmp.c_str(), AVIO_FLAG_WRITE), out_file, "cannot open for writing");
    AVDictionary* mux_opts = nullptr;
    av_dict_set(&mux_opts, "mpegts_flags", "+resend_headers", 0);
    const int header = avformat_write_header(out.ctx, &mux_opts);
    av_dict_free(&mux_opts);
    Check(header, out_file, "cannot write the stream header");

    Frame frame;
    frame.f->format = AV_PIX_FMT_YUV420P;
    frame.f->width = info.image_width_px;
    frame.f->height = info.image_height_px;
    Check(av_frame_get_buffer(frame.f, 0), out_file, "frame buffer");
    Packet pkt;
    for (int k = 1; k <= info.length_frames; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "%06d", k);
      const fs::path p = img / (std::string(name) + info.image_ext);
      const cv::Mat bgr = cv::imread(p.string(), cv::IMREAD_COLOR);
      if (bgr.empty()) throw InputError(p.string(), "missing or unreadable frame image");
      if (bgr.cols != info.image_width_px || bgr.rows != info.image_height_px)
        throw InputError(p.string(), "image size differs from seqinfo.ini's");
      cv::Mat yuv;
      cv::cvtColor(bgr, yuv, cv::COLOR_BGR2YUV_I420);
      Check(av_frame_make_writable(frame.f), out_file, "frame buffer");
      const int w = info.image_width_px, h = info.image_height_px;
      const uint8_t* src = yuv.ptr<uint8_t>();
      for (int y = 0; y < h; ++y) std::copy_n(src + y * w, w, frame.f->data[0] + y * frame.f->linesize[0]);
      const uint8_t* u = src + w * h;
      const uint8_t* v = u + (w / 2) * (h / 2);
      for (int y = 0; y < h / 2; ++y) {
        std::copy_n(u + y * (w / 2), w / 2, frame.f->data[1] + y * frame.f->linesize[1]);
        std::copy_n(v + y * (w / 2), w / 2, frame.f->data[2] + y * frame.f->linesize[2]);
      }
      frame.f->pts = k - 1;
      Check(avcodec_send_frame(enc.ctx, frame.f), out_file, "H.264 encoder");
      WriteEncoded(enc.ctx, out.ctx, vs, pkt.p, out_file);
      if (ks && size_t(k) <= md.size() && !IsFrameWithoutMetadata(md[size_t(k - 1)])) {
        // Each access unit is one Metadata AU cell (ISO/IEC 13818-1 2.12.4, what a synchronous
        // metadata stream carries; FFmpeg's muxer leaves it to the caller and its demuxer strips
        // it): metadata_service_id 0, a sequence number, cell_fragment_indication 11 (a whole
        // cell), decoder_config_flag 0, random_access_indicator 1, reserved 1111, the length.
        const std::string packet = geometry::misb0601::EncodePacket(md[size_t(k - 1)]);
        std::string klv = {char(0), char((k - 1) & 0xff), char(0xDF), char(packet.size() >> 8),
                           char(packet.size() & 0xff)};
        klv += packet;
        Packet kp;
        Check(av_new_packet(kp.p, int(klv.size())), out_file, "KLV packet");
        std::copy(klv.begin(), klv.end(), kp.p->data);
        kp.p->pts = kp.p->dts = av_rescale_q(k - 1, tb, ks->time_base);
        kp.p->stream_index = ks->index;
        Check(av_interleaved_write_frame(out.ctx, kp.p), out_file, "writing KLV");
        ++summary.klv_packets;
      }
      ++summary.frames;
    }
    Check(avcodec_send_frame(enc.ctx, nullptr), out_file, "H.264 encoder");
    WriteEncoded(enc.ctx, out.ctx, vs, pkt.p, out_file);
    Check(av_write_trailer(out.ctx), out_file, "cannot finish the stream");
  }
  fs::rename(tmp, out_file, ec);
  if (ec) throw InputError(out_file, "cannot write: " + ec.message());
  return summary;
}

ImportSummary ImportFile(const std::string& in_file, const std::string& sequence_dir,
                         const std::string& klv_file) {
  av_log_set_level(AV_LOG_ERROR);
  CheckReadableFile(in_file);
  FormatIn in;
  if (avformat_open_input(&in.ctx, in_file.c_str(), nullptr, nullptr) < 0)
    throw InputError(in_file, "FFmpeg cannot read this file as a media container");
  Check(avformat_find_stream_info(in.ctx, nullptr), in_file, "no stream information");
  const int vi = av_find_best_stream(in.ctx, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (vi < 0) throw InputError(in_file, "no video stream");
  int ki = -1;
  for (unsigned i = 0; i < in.ctx->nb_streams; ++i)
    if (in.ctx->streams[i]->codecpar->codec_id == AV_CODEC_ID_SMPTE_KLV) ki = int(i);
  AVStream* vs = in.ctx->streams[vi];
  const AVCodec* dec = avcodec_find_decoder(vs->codecpar->codec_id);
  if (!dec) throw InputError(in_file, "no decoder for its video codec");
  Codec d;
  d.ctx = avcodec_alloc_context3(dec);
  Check(avcodec_parameters_to_context(d.ctx, vs->codecpar), in_file, "video parameters");
  d.ctx->thread_count = 1;
  Check(avcodec_open2(d.ctx, dec, nullptr), in_file, "cannot open the video decoder");

  ImportSummary summary;
  AVRational rate = vs->avg_frame_rate.num > 0 ? vs->avg_frame_rate : vs->r_frame_rate;
  if (rate.num <= 0) rate = {25, 1};
  summary.frame_rate_hz = av_q2d(rate);

  const fs::path seq(sequence_dir);
  std::error_code ec;
  for (const char* f : {"seqinfo.ini", "metadata.csv"}) RemoveFileIfPresent((seq / f).string());
  fs::create_directories(seq / "img1", ec);
  if (!fs::is_directory(seq / "img1", ec)) throw InputError((seq / "img1").string(), "cannot create folder");
  for (const auto& entry : fs::directory_iterator(seq / "img1"))
    if (entry.path().extension() == ".jpg") RemoveFileIfPresent(entry.path().string());

  // Video frames (their presentation times, s) and KLV packets (time, bytes).
  std::vector<double> frame_t;
  std::vector<std::pair<double, std::string>> klv;
  SwsContext* sws = nullptr;
  int width = 0, height = 0;
  Frame frame;
  Packet pkt;
  const auto take_frames = [&]() {
    for (;;) {
      const int r = avcodec_receive_frame(d.ctx, frame.f);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return;
      Check(r, in_file, "video decoder");
      width = frame.f->width;
      height = frame.f->height;
      sws = sws_getCachedContext(sws, width, height, AVPixelFormat(frame.f->format), width, height,
                                 AV_PIX_FMT_BGR24, SWS_BICUBIC, nullptr, nullptr, nullptr);
      cv::Mat bgr(height, width, CV_8UC3);
      uint8_t* dst[1] = {bgr.data};
      const int dst_stride[1] = {int(bgr.step)};
      sws_scale(sws, frame.f->data, frame.f->linesize, 0, height, dst, dst_stride);
      const int64_t pts = frame.f->best_effort_timestamp;
      frame_t.push_back(pts == AV_NOPTS_VALUE ? double(frame_t.size()) / summary.frame_rate_hz
                                              : double(pts) * av_q2d(vs->time_base));
      char name[32];
      std::snprintf(name, sizeof name, "%06zu.jpg", frame_t.size());
      std::vector<uchar> bytes;
      cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, 95});
      WriteFileAtomically((seq / "img1" / name).string(), std::string(bytes.begin(), bytes.end()));
    }
  };
  while (av_read_frame(in.ctx, pkt.p) >= 0) {
    if (pkt.p->stream_index == vi) {
      Check(avcodec_send_packet(d.ctx, pkt.p), in_file, "video decoder");
      take_frames();
    } else if (pkt.p->stream_index == ki) {
      const AVStream* ks = in.ctx->streams[ki];
      const int64_t pts = pkt.p->pts != AV_NOPTS_VALUE ? pkt.p->pts : pkt.p->dts;
      klv.push_back({pts == AV_NOPTS_VALUE ? std::numeric_limits<double>::quiet_NaN()
                                           : double(pts) * av_q2d(ks->time_base),
                     std::string(reinterpret_cast<const char*>(pkt.p->data), size_t(pkt.p->size))});
    }
    av_packet_unref(pkt.p);
  }
  avcodec_send_packet(d.ctx, nullptr);
  take_frames();
  sws_freeContext(sws);
  summary.frames = int(frame_t.size());
  if (summary.frames == 0) throw InputError(in_file, "no video frame could be decoded");

  // Decoded KLV packets with their times: the stream's PTS, or (a raw KLV file) the precision
  // time stamp relative to the first packet's, the first at the first frame.
  std::vector<std::pair<double, FrameMetadata>> packets;
  const auto add = [&](double t, const std::string& bytes, bool timestamps) {
    int failed = 0;
    for (const auto& p : geometry::misb0601::DecodeStream(bytes, &failed)) {
      ++summary.klv_packets;
      if (!p.ok()) {
        ++summary.klv_corrupt;
        std::fprintf(stderr, "warning: %s: KLV packet at byte %zu skipped: %s\n", in_file.c_str(),
                     p.offset, p.error.c_str());
        continue;
      }
      packets.push_back({timestamps ? double(p.metadata.precision_time_stamp_us) * 1e-6 : t, p.metadata});
    }
  };
  if (!klv_file.empty()) {
    CheckReadableFile(klv_file);
    std::ifstream k(klv_file, std::ios::binary);
    std::ostringstream s;
    s << k.rdbuf();
    add(0, s.str(), true);
    if (!packets.empty()) {
      const double t0 = packets.front().first - frame_t.front();
      for (auto& p : packets) p.first -= t0;
    }
  } else {
    for (const auto& [t, bytes] : klv) add(t, bytes, false);
  }

  SequenceInfo info;
  info.name = fs::path(in_file).stem().string();
  info.frame_rate_hz = summary.frame_rate_hz;
  info.length_frames = summary.frames;
  info.image_width_px = width;
  info.image_height_px = height;
  if (!packets.empty()) {
    std::vector<FrameMetadata> rows;
    const double half = 0.5 / summary.frame_rate_hz;
    for (size_t i = 0; i < frame_t.size(); ++i) {
      const std::pair<double, FrameMetadata>* best = nullptr;
      for (const auto& p : packets)
        if (!best || std::fabs(p.first - frame_t[i]) < std::fabs(best->first - frame_t[i])) best = &p;
      FrameMetadata m;
      if (best && std::fabs(best->first - frame_t[i]) <= half + 1e-9) {
        m = best->second;
      } else {
        m = FrameWithoutMetadata(int(i + 1));
        ++summary.frames_without_metadata;
      }
      m.frame = int(i + 1);
      rows.push_back(m);
    }
    WriteMetadata((seq / "metadata.csv").string(), rows);
  } else {
    summary.frames_without_metadata = summary.frames;
  }
  WriteSequenceInfo((seq / "seqinfo.ini").string(), info);
  return summary;
}

}  // namespace skytrack::media
