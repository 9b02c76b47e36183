// MP4 output through FFmpeg: RGBA -> yuv420p (libswscale), encode (libavcodec: libx264 if this
// FFmpeg build has it, else mpeg4), mux (libavformat, the mp4 muxer). One frame, one packet and
// one conversion context live for the whole file and are reused.
#include "video/video_writer.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "video/ffmpeg_handles.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include "io/output_path.h"
#include "io/user_error.h"
#include "video/frame_reader.h"

namespace rw {
namespace fs = std::filesystem;

namespace {

struct OutputCloser {
  void operator()(AVFormatContext* p) const {
    if (p->pb) avio_closep(&p->pb);
    avformat_free_context(p);
  }
};


}  // namespace

struct VideoWriter::Impl {
  std::string path;
  fs::path tmp;
  int width = 0, height = 0;          // what frames must be
  int enc_width = 0, enc_height = 0;  // rounded up to even
  std::string codec;
  std::unique_ptr<AVFormatContext, OutputCloser> out;
  ffmpeg::Codec enc;
  ffmpeg::FramePtr frame;
  ffmpeg::Packet packet;
  ffmpeg::Sws sws;
  AVStream* stream = nullptr;
  std::vector<uint8_t> padded;  // the frame with its edge repeated, for odd sizes only
  int written = 0;
  bool tmp_exists = false;
  bool closed = false;
  bool failed = false;

  ~Impl() { discard(); }

  // Frees FFmpeg's state (closing the temporary file) and removes the temporary file.
  void discard() noexcept {
    sws.reset();
    packet.reset();
    frame.reset();
    enc.reset();
    out.reset();
    if (tmp_exists) {
      std::error_code ec;
      fs::remove(tmp, ec);
      tmp_exists = false;
    }
  }

  [[noreturn]] void fail(const std::string& what) {
    failed = true;
    discard();
    throw file_error(path, what);
  }

  void check(int ret, const std::string& what) {
    if (ret < 0) fail(what + ": " + ffmpeg::error_text(ret));
  }

  // Packets the encoder has ready, into the file.
  void drain() {
    for (;;) {
      const int ret = avcodec_receive_packet(enc.get(), packet.get());
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
      check(ret, "the " + codec + " encoder failed");
      // Encoders leave the duration unset; without it the muxer ends the video at the last
      // frame's start, one frame short.
      if (packet->duration == 0) packet->duration = 1;
      av_packet_rescale_ts(packet.get(), enc->time_base, stream->time_base);
      packet->stream_index = stream->index;
      const int w = av_interleaved_write_frame(out.get(), packet.get());  // takes the packet
      check(w, "cannot write");
    }
  }

  void open_encoder(const AVCodec* c, AVRational rate) {
    enc.reset(avcodec_alloc_context3(c));
    if (!enc) throw std::bad_alloc();
    enc->width = enc_width;
    enc->height = enc_height;
    enc->pix_fmt = AV_PIX_FMT_YUV420P;
    enc->time_base = av_inv_q(rate);  // one tick a frame
    enc->framerate = rate;
    enc->sample_aspect_ratio = {1, 1};
    // What the conversion below produces; players assume BT.709 for HD sizes when untagged.
    enc->colorspace = AVCOL_SPC_SMPTE170M;
    enc->color_primaries = AVCOL_PRI_SMPTE170M;
    enc->color_trc = AVCOL_TRC_SMPTE170M;
    enc->color_range = AVCOL_RANGE_MPEG;
    enc->thread_count = 0;  // as many as there are cores
    // One level quieter: libx264's banner (info) stays out of stderr, warnings and errors do not.
    enc->log_level_offset = AV_LOG_VERBOSE - AV_LOG_INFO;
    if (out->oformat->flags & AVFMT_GLOBALHEADER) enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    AVDictionary* options = nullptr;
    if (c->id == AV_CODEC_ID_H264) {
      // crf 18: visually near-lossless; preset fast: most of medium's compression at about twice
      // its speed. log=0: x264's own messages at error level only (not its banner and stats).
      av_dict_set(&options, "preset", "fast", 0);
      av_dict_set(&options, "crf", "18", 0);
      av_dict_set(&options, "x264-params", "log=0", 0);
    } else {
      // mpeg4: fixed quantiser 3 (1 best .. 31), a key frame a second.
      enc->flags |= AV_CODEC_FLAG_QSCALE;
      enc->global_quality = FF_QP2LAMBDA * 3;
      enc->gop_size = std::max(1, int(std::lround(av_q2d(rate))));
      enc->max_b_frames = 0;
    }
    const int ret = avcodec_open2(enc.get(), c, &options);
    av_dict_free(&options);
    if (ret < 0) fail("cannot open the " + std::string(c->name) + " encoder: " + ffmpeg::error_text(ret));
    codec = c->name;
  }

  void open(const VideoWriterOptions& options, double fps) {
    // Rational rate for the time base; mpeg4 codes the time base in 16 bits.
    const AVRational rate = av_d2q(fps, 65535);
    if (rate.num <= 0 || rate.den <= 0) throw file_error(path, "cannot use a frame rate of " + std::to_string(fps));

    AVFormatContext* raw = nullptr;
    int ret = avformat_alloc_output_context2(&raw, nullptr, "mp4", nullptr);
    if (ret < 0 || !raw) throw file_error(path, "this FFmpeg cannot write MP4: " + ffmpeg::error_text(ret));
    out.reset(raw);

    const AVCodec* c = options.prefer_h264 ? avcodec_find_encoder_by_name("libx264") : nullptr;
    if (!c) c = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
    if (!c) throw file_error(path, "this FFmpeg has neither the libx264 nor the mpeg4 encoder");
    open_encoder(c, rate);

    stream = avformat_new_stream(out.get(), nullptr);
    if (!stream) throw std::bad_alloc();
    check(avcodec_parameters_from_context(stream->codecpar, enc.get()), "cannot set up the video stream");
    stream->time_base = enc->time_base;  // the muxer may refine it; packets are rescaled
    stream->avg_frame_rate = rate;
    stream->sample_aspect_ratio = enc->sample_aspect_ratio;

    // "file:" keeps a colon in the path from naming a protocol.
    ret = avio_open(&out->pb, ("file:" + tmp.string()).c_str(), AVIO_FLAG_WRITE);
    if (ret < 0) fail("cannot write: " + ffmpeg::error_text(ret));
    tmp_exists = true;
    check(avformat_write_header(out.get(), nullptr), "cannot write the MP4 header");

    frame.reset(av_frame_alloc());
    packet.reset(av_packet_alloc());
    if (!frame || !packet) throw std::bad_alloc();
    frame->format = AV_PIX_FMT_YUV420P;
    frame->width = enc_width;
    frame->height = enc_height;
    frame->sample_aspect_ratio = enc->sample_aspect_ratio;
    frame->colorspace = enc->colorspace;
    frame->color_range = enc->color_range;
    check(av_frame_get_buffer(frame.get(), 0), "cannot allocate a frame");

    // BT.601 limited range is swscale's default for RGB -> YUV, matching the tags above.
    sws.reset(sws_getContext(enc_width, enc_height, AV_PIX_FMT_RGBA, enc_width, enc_height, AV_PIX_FMT_YUV420P,
                             SWS_BILINEAR, nullptr, nullptr, nullptr));
    if (!sws) fail("cannot convert RGBA to yuv420p");
  }

  void write(const Image& image) {
    if (closed || failed) throw std::logic_error("VideoWriter::write after close() or a failure");
    if (image.width != width || image.height != height ||
        image.rgba.size() != std::size_t(width) * std::size_t(height) * 4) {
      throw file_error(path, "frame " + std::to_string(written) + " is " + size_text(image.width, image.height) +
                                 ", the video is " + size_text(width, height));
    }
    const uint8_t* src = image.rgba.data();
    int src_stride = width * 4;
    if (enc_width != width || enc_height != height) {
      // Odd size: repeat the last column and / or row.
      const std::size_t row = std::size_t(width) * 4, enc_row = std::size_t(enc_width) * 4;
      padded.resize(enc_row * std::size_t(enc_height));
      for (int y = 0; y < enc_height; ++y) {
        const uint8_t* s = src + row * std::size_t(std::min(y, height - 1));
        uint8_t* d = padded.data() + enc_row * std::size_t(y);
        std::memcpy(d, s, row);
        if (enc_width != width) std::memcpy(d + row, s + row - 4, 4);
      }
      src = padded.data();
      src_stride = int(enc_row);
    }
    check(av_frame_make_writable(frame.get()), "cannot allocate a frame");
    const uint8_t* planes[4] = {src, nullptr, nullptr, nullptr};
    const int strides[4] = {src_stride, 0, 0, 0};
    sws_scale(sws.get(), planes, strides, 0, enc_height, frame->data, frame->linesize);
    frame->pts = written;
    const int ret = avcodec_send_frame(enc.get(), frame.get());
    check(ret, "the " + codec + " encoder failed on frame " + std::to_string(written));
    ++written;
    drain();
  }

  void close() {
    if (closed) return;
    if (failed) throw std::logic_error("VideoWriter::close after a failure");
    check(avcodec_send_frame(enc.get(), nullptr), "the " + codec + " encoder failed while flushing");
    drain();
    check(av_write_trailer(out.get()), "cannot finish the MP4 file");
    const int ret = avio_closep(&out->pb);
    if (ret < 0) fail("cannot write: " + ffmpeg::error_text(ret));
    std::error_code ec;
    fs::rename(tmp, fs::path(path), ec);
    if (ec) fail("cannot write: " + ec.message());
    tmp_exists = false;
    closed = true;
    discard();
  }
};

VideoWriter VideoWriter::open(const std::string& path, int width, int height, double fps,
                              const VideoWriterOptions& options) {
  const fs::path final_path(path);
  if (lower_extension(path) != ".mp4") {
    throw file_error(path, "cannot write a video here: the name must end in .mp4");
  }
  if (width <= 0 || height <= 0) throw file_error(path, "cannot write a video of " + size_text(width, height));
  if (!std::isfinite(fps) || fps <= 0 || fps > 1000) {
    throw file_error(path, "cannot write a video at " + std::to_string(fps) + " frames/s (0 < fps <= 1000)");
  }
  const fs::path folder = final_path.parent_path().empty() ? fs::path(".") : final_path.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw file_error(path, "cannot write: the folder " + folder.string() + " does not exist");
  if (fs::is_directory(final_path, ec)) throw file_error(path, "cannot write: it is a folder");

  auto impl = std::make_unique<Impl>();
  impl->path = path;
  std::string tmp_name = final_path.filename().string();  // ".<name>.tmp<pid>", as io/atomic_file.cpp
  tmp_name.insert(tmp_name.begin(), '.');
  tmp_name += ".tmp" + std::to_string(::getpid());
  impl->tmp = final_path.parent_path() / tmp_name;
  impl->width = width;
  impl->height = height;
  impl->enc_width = width + (width & 1);
  impl->enc_height = height + (height & 1);
  impl->open(options, fps);  // on an exception impl's destructor removes the temporary file
  return VideoWriter(std::move(impl));
}

VideoWriter::VideoWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VideoWriter::VideoWriter(VideoWriter&&) noexcept = default;
VideoWriter& VideoWriter::operator=(VideoWriter&&) noexcept = default;
VideoWriter::~VideoWriter() = default;

void VideoWriter::write(const Image& rgba) { impl_->write(rgba); }
void VideoWriter::close() { impl_->close(); }
std::string VideoWriter::codec_name() const { return impl_->codec; }
int VideoWriter::width() const { return impl_->width; }
int VideoWriter::height() const { return impl_->height; }
int VideoWriter::encoded_width() const { return impl_->enc_width; }
int VideoWriter::encoded_height() const { return impl_->enc_height; }
int VideoWriter::frames_written() const { return impl_->written; }

}  // namespace rw
