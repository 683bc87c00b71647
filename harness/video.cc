#include "video.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <cstdio>
#include <filesystem>

namespace equivbench {

namespace {

std::string av_message(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

// Owns every FFmpeg object of one encoding, released in the right order whatever happens.
struct Encoding {
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* scale = nullptr;
  bool file_open = false;
  ~Encoding() {
    sws_freeContext(scale);
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&codec);
    if (format && file_open) avio_closep(&format->pb);
    avformat_free_context(format);
  }
  // Sends one frame (nullptr flushes) and writes every packet the encoder has ready.
  int send(AVFrame* f, AVStream* stream) {
    int rc = avcodec_send_frame(codec, f);
    if (rc < 0) return rc;
    while ((rc = avcodec_receive_packet(codec, packet)) >= 0) {
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      if ((rc = av_interleaved_write_frame(format, packet)) < 0) return rc;
    }
    return rc == AVERROR(EAGAIN) || rc == AVERROR_EOF ? 0 : rc;
  }
};

}  // namespace

Status write_webm(const std::string& path, const std::vector<RgbImage>& frames, int fps) {
  if (frames.empty()) return Status::error(path + ": no frames to encode");
  const int width = frames[0].width & ~1, height = frames[0].height & ~1;  // 4:2:0 wants even sizes
  if (width < 2 || height < 2)
    return Status::error(path + ": frames of " + std::to_string(frames[0].width) + "x" +
                         std::to_string(frames[0].height) + " pixels are too small");
  av_log_set_level(AV_LOG_ERROR);  // the encoder's banner is not news; its errors come back as codes
  const std::string partial = path + ".partial";
  auto fail = [&](const std::string& what, int code) {
    std::remove(partial.c_str());
    return Status::error(path + ": " + what + (code < 0 ? ": " + av_message(code) : std::string()));
  };
  Encoding e;
  {
    int rc = avformat_alloc_output_context2(&e.format, nullptr, "webm", partial.c_str());
    if (rc < 0 || !e.format) return fail("cannot set up a WebM file", rc);
    const AVCodec* vp9 = avcodec_find_encoder(AV_CODEC_ID_VP9);
    if (!vp9) return fail("this FFmpeg build has no VP9 encoder (Debian's libavcodec has libvpx)", 0);
    AVStream* stream = avformat_new_stream(e.format, nullptr);
    e.codec = avcodec_alloc_context3(vp9);
    if (!stream || !e.codec) return fail("out of memory", 0);
    e.codec->width = width;
    e.codec->height = height;
    e.codec->pix_fmt = AV_PIX_FMT_YUV420P;
    e.codec->time_base = {1, fps};
    e.codec->framerate = {fps, 1};
    e.codec->gop_size = 2 * fps;
    e.codec->thread_count = 1;  // the cell's thread budget belongs to the policy
    e.codec->bit_rate = 0;      // constant quality (crf) instead
    if (e.format->oformat->flags & AVFMT_GLOBALHEADER) e.codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    av_opt_set(e.codec->priv_data, "crf", "42", 0);
    av_opt_set(e.codec->priv_data, "deadline", "realtime", 0);
    av_opt_set(e.codec->priv_data, "cpu-used", "8", 0);
    if ((rc = avcodec_open2(e.codec, vp9, nullptr)) < 0) return fail("cannot open the VP9 encoder", rc);
    if ((rc = avcodec_parameters_from_context(stream->codecpar, e.codec)) < 0) return fail("codec parameters", rc);
    stream->time_base = e.codec->time_base;
    if ((rc = avio_open(&e.format->pb, partial.c_str(), AVIO_FLAG_WRITE)) < 0) return fail("cannot create", rc);
    e.file_open = true;
    if ((rc = avformat_write_header(e.format, nullptr)) < 0) return fail("cannot write the header", rc);
    e.frame = av_frame_alloc();
    e.packet = av_packet_alloc();
    if (!e.frame || !e.packet) return fail("out of memory", 0);
    e.frame->format = AV_PIX_FMT_YUV420P;
    e.frame->width = width;
    e.frame->height = height;
    if ((rc = av_frame_get_buffer(e.frame, 0)) < 0) return fail("frame buffer", rc);
    e.scale = sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P, SWS_BILINEAR, nullptr,
                             nullptr, nullptr);
    if (!e.scale) return fail("cannot convert RGB to YUV", 0);
    for (size_t i = 0; i < frames.size(); ++i) {
      const RgbImage& f = frames[i];
      if (f.width != frames[0].width || f.height != frames[0].height)
        return fail("frame " + std::to_string(i) + " has another size than the first", 0);
      if ((rc = av_frame_make_writable(e.frame)) < 0) return fail("frame buffer", rc);
      const uint8_t* src[1] = {f.rgb.data()};
      const int stride[1] = {3 * f.width};
      sws_scale(e.scale, src, stride, 0, height, e.frame->data, e.frame->linesize);
      e.frame->pts = static_cast<int64_t>(i);
      if ((rc = e.send(e.frame, stream)) < 0) return fail("encoding frame " + std::to_string(i) + " failed", rc);
    }
    if ((rc = e.send(nullptr, stream)) < 0) return fail("flushing the encoder failed", rc);
    if ((rc = av_write_trailer(e.format)) < 0) return fail("cannot finish the file", rc);
  }
  avio_closep(&e.format->pb);
  e.file_open = false;
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) return fail("cannot rename into place: " + ec.message(), 0);
  return Status::success();
}

}  // namespace equivbench
