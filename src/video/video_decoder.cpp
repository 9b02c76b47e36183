// Video files through FFmpeg: demux (libavformat), decode (libavcodec), convert to RGBA
// (libswscale). One packet, one decoded frame and one conversion context live for the whole
// stream and are reused, so memory does not grow with the length of the video.
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <filesystem>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <vector>

#include "video/ffmpeg_handles.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include "io/user_error.h"
#include "video/frame_reader.h"

namespace rw {
namespace {

struct FormatCloser {
  void operator()(AVFormatContext* p) const { avformat_close_input(&p); }
};

// FFmpeg logs to stderr, around our one-line errors and in pieces ("[mov @ 0x...] moov atom not
// found"). Its log is taken over instead: the last error line is kept, and an error of ours that
// follows it carries it as detail; only fatal messages still reach stderr.
std::mutex log_mutex;
std::string last_log_error;

void log_to_detail(void* context, int level, const char* format, va_list args) {
  if (level > AV_LOG_ERROR) return;
  va_list copy;
  va_copy(copy, args);
  char line[1024] = {};
  int print_prefix = 0;  // no "[demuxer @ address]"
  av_log_format_line2(context, level, format, copy, line, sizeof line, &print_prefix);
  va_end(copy);
  std::string text = line;
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  if (!text.empty()) {
    const std::lock_guard lock(log_mutex);
    last_log_error = std::move(text);
  }
  if (level <= AV_LOG_FATAL) av_log_default_callback(context, level, format, args);
}

void take_over_ffmpeg_log() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_callback(log_to_detail); });
}

void clear_log_detail() {
  const std::lock_guard lock(log_mutex);
  last_log_error.clear();
}

// "Invalid data found when processing input (moov atom not found)"
std::string with_detail(int error) {
  std::string text = ffmpeg::error_text(error);
  const std::lock_guard lock(log_mutex);
  if (!last_log_error.empty() && last_log_error != text) text += " (" + last_log_error + ")";
  return text;
}

// The demuxers FFmpeg uses for the containers the extensions promise. Others are refused after
// probing, which also keeps playlist and concat demuxers from opening further files.
bool is_accepted_container(const char* name) {
  const std::string n = name;
  return n == "mov,mp4,m4a,3gp,3g2,mj2" || n == "avi" || n == "matroska,webm";
}

bool is_full_range_yuv(AVPixelFormat f) {
  return f == AV_PIX_FMT_YUVJ420P || f == AV_PIX_FMT_YUVJ422P || f == AV_PIX_FMT_YUVJ444P ||
         f == AV_PIX_FMT_YUVJ440P || f == AV_PIX_FMT_YUVJ411P;
}

class VideoDecoder final : public FrameReader {
 public:
  VideoDecoder(const std::string& path, const FrameRange& range, const FrameSourceOptions& options)
      : path_(path), range_(range), limits_(options.limits) {
    take_over_ffmpeg_log();
    open_container();
    open_decoder();
    frame_.reset(av_frame_alloc());
    packet_.reset(av_packet_alloc());
    if (!frame_ || !packet_) throw std::bad_alloc();

    // Frames before the range are decoded and dropped rather than reached by seeking: seeking
    // lands on key frames, and counting frames exactly is what the range promises.
    while (decoded_ <= range_.first) {
      if (!decode()) {
        if (decoded_ == 0) throw file_error(path_, "the video has no frames");
        throw file_error(path_, range_text(range_) + " starts past the last frame, " + std::to_string(decoded_ - 1) +
                                    " (the video has " + std::to_string(decoded_) + " frames)");
      }
      if (decoded_ <= range_.first) av_frame_unref(frame_.get());
    }
    pending_ = true;
  }

  bool next(Frame& out) override {
    if (pending_) {
      pending_ = false;
    } else if (done_ || (range_.last >= 0 && decoded_ > range_.last) || !decode()) {
      done_ = true;
      return false;
    }
    convert(out);
    return true;
  }

 private:
  void check_size(int w, int h, const std::string& what) const {
    if (w <= 0 || h <= 0) throw file_error(path_, what + " has no size (" + size_text(w, h) + ")");
    if (w > limits_.max_side || h > limits_.max_side) {
      throw file_error(path_, what + " is " + size_text(w, h) + ", over the limit of " +
                                  std::to_string(limits_.max_side) + " pixels a side");
    }
    if (int64_t(w) * h > limits_.max_pixels) {
      throw file_error(path_, what + " is " + size_text(w, h) + " (" + std::to_string(int64_t(w) * h) +
                                  " pixels), over the limit of " + std::to_string(limits_.max_pixels) + " pixels");
    }
  }

  void open_container() {
    // Only the local file: "file:" keeps a path with a colon from naming a protocol, and the
    // whitelist keeps anything inside the file from reaching the network.
    std::error_code ec;
    if (std::filesystem::is_regular_file(path_, ec) && std::filesystem::file_size(path_, ec) == 0 && !ec) {
      throw file_error(path_, "file is empty");
    }
    clear_log_detail();
    AVDictionary* raw_options = nullptr;
    av_dict_set(&raw_options, "protocol_whitelist", "file", 0);
    AVFormatContext* raw = nullptr;
    const int opened = avformat_open_input(&raw, ("file:" + path_).c_str(), nullptr, &raw_options);
    av_dict_free(&raw_options);
    if (opened == AVERROR(ENOENT) || opened == AVERROR(EACCES) || opened == AVERROR(EISDIR)) {
      throw file_error(path_, "cannot read: " + ffmpeg::error_text(opened));
    }
    if (opened < 0) throw file_error(path_, "not a video FFmpeg can read: " + with_detail(opened));
    format_.reset(raw);
    if (!is_accepted_container(format_->iformat->name)) {
      throw file_error(path_, std::string("not an MP4, MOV, AVI or MKV video (FFmpeg reads it as ") +
                                  format_->iformat->long_name + ")");
    }

    // Probing for stream parameters decodes a few frames, so the declared sizes are checked
    // first, and the probing decoders get the pixel limit too in case a stream declared none.
    const unsigned streams = format_->nb_streams;
    for (unsigned i = 0; i < streams; ++i) {
      const AVStream* s = format_->streams[i];
      const AVCodecParameters* p = s->codecpar;
      if (p->codec_type == AVMEDIA_TYPE_VIDEO && !(s->disposition & AV_DISPOSITION_ATTACHED_PIC) &&
          (p->width > 0 || p->height > 0)) {
        check_size(p->width, p->height, "the video");
      }
    }
    std::vector<AVDictionary*> probe_options(streams, nullptr);
    for (AVDictionary*& d : probe_options) av_dict_set_int(&d, "max_pixels", limits_.max_pixels, 0);
    clear_log_detail();
    const int probed = avformat_find_stream_info(format_.get(), streams ? probe_options.data() : nullptr);
    for (AVDictionary*& d : probe_options) av_dict_free(&d);
    if (probed < 0) throw file_error(path_, "not a video FFmpeg can read: " + with_detail(probed));
  }

  void open_decoder() {
    const AVCodec* codec = nullptr;
    stream_ = av_find_best_stream(format_.get(), AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
    if (stream_ == AVERROR_STREAM_NOT_FOUND) throw file_error(path_, "no video stream in the file");
    AVStream* stream = stream_ >= 0 ? format_->streams[stream_] : nullptr;
    if (stream_ == AVERROR_DECODER_NOT_FOUND || (stream_ >= 0 && codec == nullptr)) {
      throw file_error(path_, "this FFmpeg cannot decode the video's codec");
    }
    if (stream_ < 0) throw file_error(path_, "cannot choose a video stream: " + ffmpeg::error_text(stream_));
    check_size(stream->codecpar->width, stream->codecpar->height, "the video");
    width = stream->codecpar->width;
    height = stream->codecpar->height;

    codec_.reset(avcodec_alloc_context3(codec));
    if (!codec_) throw std::bad_alloc();
    int ret = avcodec_parameters_to_context(codec_.get(), stream->codecpar);
    if (ret < 0) throw file_error(path_, "cannot set up the " + std::string(codec->name) + " decoder: " + ffmpeg::error_text(ret));
    codec_->pkt_timebase = stream->time_base;
    codec_->max_pixels = limits_.max_pixels;
    codec_->thread_count = 0;  // as many as there are cores
    clear_log_detail();
    ret = avcodec_open2(codec_.get(), codec, nullptr);
    if (ret < 0) throw file_error(path_, "cannot open the " + std::string(codec->name) + " decoder: " + with_detail(ret));

    // Tracking steps from frame to frame, not through time, so the rate is only passed on (to a
    // motion file, an output video).
    AVRational rate = stream->avg_frame_rate;
    if (rate.num <= 0 || rate.den <= 0) rate = av_guess_frame_rate(format_.get(), stream, nullptr);
    fps = rate.num > 0 && rate.den > 0 ? av_q2d(rate) : 25.0;

    int64_t total = stream->nb_frames;
    if (total <= 0 && stream->duration != AV_NOPTS_VALUE && stream->duration > 0) {
      total = std::llround(double(stream->duration) * av_q2d(stream->time_base) * fps);
    } else if (total <= 0 && format_->duration != AV_NOPTS_VALUE && format_->duration > 0) {
      total = std::llround(double(format_->duration) / AV_TIME_BASE * fps);
    }
    if (total > 0) {
      const int64_t end = range_.last < 0 ? total : std::min<int64_t>(total, int64_t(range_.last) + 1);
      frame_count_hint = int(std::clamp<int64_t>(end - range_.first, 0, INT32_MAX));
    }
  }

  // Decodes the next frame into frame_; false at the end of the stream.
  bool decode() {
    for (;;) {
      const int ret = avcodec_receive_frame(codec_.get(), frame_.get());
      if (ret == 0) break;
      if (ret == AVERROR_EOF) return false;
      if (ret != AVERROR(EAGAIN)) throw decode_error(ret);
      if (!feed()) return false;
    }
    if (decoded_ == 0) {
      // The container's size can disagree with the bitstream's; the bitstream is what we get.
      check_size(frame_->width, frame_->height, "frame 0");
      width = frame_->width;
      height = frame_->height;
    } else if (frame_->width != width || frame_->height != height) {
      throw file_error(path_, "frame " + std::to_string(decoded_) + " is " + size_text(frame_->width, frame_->height) +
                                  ", the video's first frame is " + size_text(width, height));
    }
    ++decoded_;
    return true;
  }

  // Sends the decoder the next packet of our stream, or the end-of-stream signal; false when
  // even that has been sent.
  bool feed() {
    if (flushed_) return false;
    // Concealed damage in earlier frames logs errors too; only this packet's may explain a failure.
    clear_log_detail();
    for (;;) {
      const int read = av_read_frame(format_.get(), packet_.get());
      if (read == AVERROR_EOF) {
        flushed_ = true;
        const int ret = avcodec_send_packet(codec_.get(), nullptr);
        if (ret < 0 && ret != AVERROR_EOF) throw decode_error(ret);
        return true;
      }
      if (read < 0) throw file_error(path_, "cannot read frame " + std::to_string(decoded_) + ": " + with_detail(read));
      if (packet_->stream_index != stream_) {
        av_packet_unref(packet_.get());
        continue;
      }
      const int ret = avcodec_send_packet(codec_.get(), packet_.get());
      av_packet_unref(packet_.get());
      if (ret < 0) throw decode_error(ret);
      return true;
    }
  }

  // Named by the frame the caller was waiting for: with B-frames or frame threads the damaged
  // packet can belong to a frame a few places later.
  UserError decode_error(int error) const {
    return file_error(path_, "cannot decode frame " + std::to_string(decoded_) + ": " + with_detail(error));
  }

  // frame_ (frame decoded_ - 1) into out as RGBA; frame_ is released for the next decode.
  void convert(Frame& out) {
    const auto format = AVPixelFormat(frame_->format);
    const bool full_range = frame_->color_range == AVCOL_RANGE_JPEG || is_full_range_yuv(format);
    if (!sws_ || format != sws_format_ || frame_->colorspace != sws_colorspace_ || full_range != sws_full_range_) {
      // Full chroma interpolation: the colours feed edge detection, and the default (chroma
      // replicated across pixel pairs) leaves 2-pixel steps at colour edges. SWS_ACCURATE_RND
      // only where the width is not a multiple of 16: it leaves the SIMD paths and, for 720x528
      // MPEG-4 on 2 busy cores, cut decode + convert from about 700 to 300 frames/s, but without
      // it FFmpeg 5.1's yuv420p → RGBA left the last columns black at some widths (66, 70 and 100
      // of those tried; 64, 78, 80, 96 and 720 were right).
      const int flags = SWS_BILINEAR | SWS_FULL_CHR_H_INT | (width % 16 ? SWS_ACCURATE_RND : 0);
      sws_.reset(sws_getContext(width, height, format, width, height, AV_PIX_FMT_RGBA, flags, nullptr, nullptr, nullptr));
      if (!sws_) {
        const char* name = av_get_pix_fmt_name(format);
        throw file_error(path_, std::string("cannot convert the video's pixel format ") + (name ? name : "(unknown)") +
                                    " to RGBA");
      }
      const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(format);
      if (desc && !(desc->flags & AV_PIX_FMT_FLAG_RGB)) {
        // The frame's own matrix (BT.709 for HD, BT.601 otherwise, as tagged); sws_getCoefficients
        // takes AVColorSpace values and falls back to BT.601 for unknown ones.
        sws_setColorspaceDetails(sws_.get(), sws_getCoefficients(frame_->colorspace), full_range ? 1 : 0,
                                 sws_getCoefficients(SWS_CS_DEFAULT), 1, 0, 1 << 16, 1 << 16);
      }
      sws_format_ = format;
      sws_colorspace_ = frame_->colorspace;
      sws_full_range_ = full_range;
    }
    out.index = decoded_ - 1;
    out.image.width = width;
    out.image.height = height;
    out.image.rgba.resize(std::size_t(width) * std::size_t(height) * 4);
    uint8_t* dst[4] = {out.image.rgba.data(), nullptr, nullptr, nullptr};
    const int dst_stride[4] = {width * 4, 0, 0, 0};
    sws_scale(sws_.get(), frame_->data, frame_->linesize, 0, height, dst, dst_stride);
    av_frame_unref(frame_.get());
  }

  std::string path_;
  FrameRange range_;
  ImageLimits limits_;
  std::unique_ptr<AVFormatContext, FormatCloser> format_;
  ffmpeg::Codec codec_;
  ffmpeg::FramePtr frame_;
  ffmpeg::Packet packet_;
  ffmpeg::Sws sws_;
  AVPixelFormat sws_format_ = AV_PIX_FMT_NONE;
  AVColorSpace sws_colorspace_ = AVCOL_SPC_UNSPECIFIED;
  bool sws_full_range_ = false;
  int stream_ = -1;
  int decoded_ = 0;       // frames the decoder has produced so far
  bool pending_ = false;  // frame_ holds the range's first frame, decoded when opening
  bool flushed_ = false;  // the end-of-stream signal has been sent to the decoder
  bool done_ = false;
};

}  // namespace

std::unique_ptr<FrameReader> open_video(const std::string& path, const FrameRange& range,
                                        const FrameSourceOptions& options) {
  return std::make_unique<VideoDecoder>(path, range, options);
}

}  // namespace rw
