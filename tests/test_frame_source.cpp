#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
}

#include "measured_memory.h"
#include "square_clip.h"
#include "temp_dir.h"
#include "user_error_check.h"
#include "image/image_io.h"
#include "io/user_error.h"
#include "video/frame_source.h"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

using rw::test::TempDir;
using rw::test::require_user_error;

namespace {

// The content of frame i of the exact-pixel clips: every channel depends on the frame index and
// the position, so a frame out of order, shifted or colour-swapped fails.
rw::Image coded_frame(int w, int h, int i) {
  rw::Image image = rw::Image::blank(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      uint8_t* p = image.pixel(x, y);
      p[0] = uint8_t(x * 3 + i * 7);
      p[1] = uint8_t(y * 5 + i * 11);
      p[2] = uint8_t(x * y + i);
      p[3] = 255;
    }
  }
  return image;
}

// Frame i of the lossy clips: a flat colour coded by the index with an 8x8 white square moving
// right 3 px a frame; flat areas survive a lossy codec to within a few levels.
const rw::test::SquareClip clip{2, 3, {0, 200, 40}, {12, -10, 8}};

void check(int ret, const char* what) {
  if (ret < 0) {
    char text[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(ret, text, sizeof text);
    throw std::runtime_error(std::string("test video writer: ") + what + ": " + text);
  }
}

struct ClipSpec {
  std::string codec = "ffv1";
  AVPixelFormat pix_fmt = AV_PIX_FMT_0RGB32;  // FFV1 codes RGB losslessly; alpha is padding
  int width = 64, height = 48, frames = 16, fps = 30;
  std::function<rw::Image(int w, int h, int i)> paint = coded_frame;
  std::function<void(int i, AVPacket*)> tamper;  // changes packet i before it is written
  bool audio_only = false;                       // a file with one audio stream and no video
};

// Encodes a clip with FFmpeg's own encoders, the container chosen by the file's extension.
void write_clip(const std::string& path, const ClipSpec& spec) {
  AVFormatContext* oc = nullptr;
  check(avformat_alloc_output_context2(&oc, nullptr, nullptr, path.c_str()), "container");
  std::unique_ptr<AVFormatContext, void (*)(AVFormatContext*)> out(oc, [](AVFormatContext* p) {
    if (p->pb) avio_closep(&p->pb);
    avformat_free_context(p);
  });
  const AVCodec* codec = avcodec_find_encoder_by_name(spec.audio_only ? "pcm_s16le" : spec.codec.c_str());
  if (!codec) throw std::runtime_error("test video writer: no encoder " + spec.codec);
  std::unique_ptr<AVCodecContext, void (*)(AVCodecContext*)> enc(avcodec_alloc_context3(codec), [](AVCodecContext* p) {
    avcodec_free_context(&p);
  });
  if (spec.audio_only) {
    enc->sample_fmt = AV_SAMPLE_FMT_S16;
    enc->sample_rate = 8000;
    av_channel_layout_default(&enc->ch_layout, 1);
    enc->time_base = {1, 8000};
  } else {
    enc->width = spec.width;
    enc->height = spec.height;
    enc->pix_fmt = spec.pix_fmt;
    enc->time_base = {1, spec.fps};
    enc->framerate = {spec.fps, 1};
    enc->gop_size = 4;
    if (codec->id == AV_CODEC_ID_MPEG4) {
      enc->flags |= AV_CODEC_FLAG_QSCALE;
      enc->global_quality = FF_QP2LAMBDA * 2;
    }
  }
  if (out->oformat->flags & AVFMT_GLOBALHEADER) enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  check(avcodec_open2(enc.get(), codec, nullptr), "encoder");
  AVStream* stream = avformat_new_stream(out.get(), nullptr);
  check(avcodec_parameters_from_context(stream->codecpar, enc.get()), "parameters");
  stream->time_base = enc->time_base;
  check(avio_open(&out->pb, path.c_str(), AVIO_FLAG_WRITE), "open");
  check(avformat_write_header(out.get(), nullptr), "header");

  std::unique_ptr<AVFrame, void (*)(AVFrame*)> frame(av_frame_alloc(), [](AVFrame* p) { av_frame_free(&p); });
  std::unique_ptr<AVPacket, void (*)(AVPacket*)> packet(av_packet_alloc(), [](AVPacket* p) { av_packet_free(&p); });
  SwsContext* sws = nullptr;
  int packets = 0;
  const auto drain = [&] {
    for (;;) {
      const int ret = avcodec_receive_packet(enc.get(), packet.get());
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
      check(ret, "encode");
      if (spec.tamper) spec.tamper(packets, packet.get());
      ++packets;
      // Encoders leave the duration unset; without it muxers end the clip at the last frame's
      // start, one frame short of what real files (and FFmpeg's own tool) record.
      if (packet->duration == 0 && !spec.audio_only) packet->duration = 1;
      av_packet_rescale_ts(packet.get(), enc->time_base, stream->time_base);
      packet->stream_index = stream->index;
      check(av_interleaved_write_frame(out.get(), packet.get()), "write");
    }
  };
  for (int i = 0; i < spec.frames; ++i) {
    av_frame_unref(frame.get());
    if (spec.audio_only) {
      frame->format = enc->sample_fmt;
      frame->nb_samples = enc->frame_size > 0 ? enc->frame_size : 800;
      frame->sample_rate = enc->sample_rate;
      check(av_channel_layout_copy(&frame->ch_layout, &enc->ch_layout), "layout");
      check(av_frame_get_buffer(frame.get(), 0), "samples");
      std::fill_n(frame->data[0], frame->nb_samples * 2, uint8_t(0));
      frame->pts = int64_t(i) * frame->nb_samples;
    } else {
      frame->format = enc->pix_fmt;
      frame->width = spec.width;
      frame->height = spec.height;
      check(av_frame_get_buffer(frame.get(), 0), "pixels");
      const rw::Image image = spec.paint(spec.width, spec.height, i);
      sws = sws_getCachedContext(sws, spec.width, spec.height, AV_PIX_FMT_RGBA, spec.width, spec.height, enc->pix_fmt,
                                 SWS_BILINEAR | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT, nullptr, nullptr, nullptr);
      const uint8_t* src[4] = {image.rgba.data(), nullptr, nullptr, nullptr};
      const int src_stride[4] = {spec.width * 4, 0, 0, 0};
      sws_scale(sws, src, src_stride, 0, spec.height, frame->data, frame->linesize);
      frame->pts = i;
    }
    check(avcodec_send_frame(enc.get(), frame.get()), "send");
    drain();
  }
  sws_freeContext(sws);
  check(avcodec_send_frame(enc.get(), nullptr), "flush");
  drain();
  check(av_write_trailer(out.get()), "trailer");
}

std::vector<rw::Frame> read_all(rw::FrameSource& source) {
  std::vector<rw::Frame> frames;
  rw::Frame frame;
  while (source.next(frame)) frames.push_back(frame);
  return frames;
}

void write_sequence(const TempDir& dir, const std::string& pattern_printf, int start, int count, int w = 64,
                    int h = 48) {
  for (int i = 0; i < count; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, pattern_printf.c_str(), start + i);
    rw::save_png(dir.file(name), coded_frame(w, h, i));
  }
}

}  // namespace

TEST_CASE("a lossless video decodes to its exact pixels, in order", "[cpu][video]") {
  TempDir dir;
  const std::string path = dir.file("clip.mkv");
  write_clip(path, {});
  rw::FrameSource source = rw::FrameSource::open(path);
  CHECK(source.width() == 64);
  CHECK(source.height() == 48);
  CHECK(source.fps() == Approx(30.0));
  // Matroska stores no frame count; the hint comes from its duration.
  CHECK(source.frame_count_hint() == 16);
  const std::vector<rw::Frame> frames = read_all(source);
  REQUIRE(frames.size() == 16);
  for (int i = 0; i < 16; ++i) {
    INFO("frame " << i);
    CHECK(frames[std::size_t(i)].index == i);
    CHECK(frames[std::size_t(i)].image.rgba == coded_frame(64, 48, i).rgba);
  }
  rw::Frame after;
  CHECK_FALSE(source.next(after));
}

TEST_CASE("a lossy MP4 decodes to approximately the colours it was made of", "[cpu][video]") {
  TempDir dir;
  for (const std::string name : {"clip.mp4", "CLIP.MOV"}) {
    INFO(name);
    const std::string path = dir.file(name);
    ClipSpec spec;
    spec.codec = "mpeg4";
    spec.pix_fmt = AV_PIX_FMT_YUV420P;
    spec.fps = 25;
    spec.paint = [](int w, int h, int i) { return clip.frame(w, h, i); };
    write_clip(path, spec);
    rw::FrameSource source = rw::FrameSource::open(path);
    CHECK(source.fps() == Approx(25.0));
    CHECK(source.frame_count_hint() == 16);  // MP4 and MOV store the count
    const std::vector<rw::Frame> frames = read_all(source);
    REQUIRE(frames.size() == 16);
    for (int i = 0; i < 16; ++i) {
      INFO("frame " << i);
      const rw::Image& image = frames[std::size_t(i)].image;
      REQUIRE(image.width == 64);
      const uint8_t* background = image.pixel(60, 4);
      const uint8_t* square = image.pixel(clip.square_x(i) + 4, clip.y + 4);
      for (int k = 0; k < 3; ++k) {
        CHECK(std::abs(int(background[k]) - clip.colour(i)[std::size_t(k)]) <= 6);
        CHECK(int(square[k]) >= 245);
      }
      CHECK(background[3] == 255);
    }
  }
}

TEST_CASE("a frame range picks frames by index", "[cpu][video]") {
  TempDir dir;
  const std::string video = dir.file("clip.AVI");  // any case of the extension
  write_clip(video, {});
  write_sequence(dir, "f%04d.png", 0, 16);
  const std::string pattern = dir.file("f%04d.png");
  for (const std::string& spec : {video, pattern}) {
    INFO(spec);
    const auto indices = [&](rw::FrameRange range) {
      rw::FrameSource source = rw::FrameSource::open(spec, range);
      std::vector<int> got;
      rw::Frame frame;
      while (source.next(frame)) {
        CHECK(frame.image.rgba == coded_frame(64, 48, frame.index).rgba);
        got.push_back(frame.index);
      }
      return got;
    };
    CHECK(indices({3, 7}) == std::vector<int>{3, 4, 5, 6, 7});
    CHECK(indices({13, -1}) == std::vector<int>{13, 14, 15});
    CHECK(indices({15, 15}) == std::vector<int>{15});
    CHECK(indices({14, 99}) == std::vector<int>{14, 15});
    CHECK(rw::FrameSource::open(spec, {3, 7}).frame_count_hint() == 5);
    require_user_error([&] { rw::FrameSource::open(spec, {16, -1}); }, spec, "starts past the last frame, 15");
    require_user_error([&] { rw::FrameSource::open(spec, {5, 3}); }, spec, "frames 5..3 is not a range");
    require_user_error([&] { rw::FrameSource::open(spec, {-1, 3}); }, spec, "is not a range");
  }
}

TEST_CASE("a printf pattern reads the numbered files from 0 or 1", "[cpu][video]") {
  TempDir dir;
  write_sequence(dir, "a_%04d.png", 0, 5);
  write_sequence(dir, "b_%03d.png", 1, 4);
  rw::save_png(dir.file("b_006.png"), coded_frame(64, 48, 0));  // after a gap: not part of it

  rw::FrameSource a = rw::FrameSource::open(dir.file("a_%04d.png"));
  CHECK(a.width() == 64);
  CHECK(a.height() == 48);
  CHECK(a.fps() == 25.0);
  CHECK(a.frame_count_hint() == 5);
  const std::vector<rw::Frame> frames = read_all(a);
  REQUIRE(frames.size() == 5);
  for (int i = 0; i < 5; ++i) CHECK(frames[std::size_t(i)].image.rgba == coded_frame(64, 48, i).rgba);

  rw::FrameSourceOptions options;
  options.sequence_fps = 12.5;
  rw::FrameSource b = rw::FrameSource::open(dir.file("b_%03d.png"), {}, options);
  CHECK(b.fps() == 12.5);
  CHECK(b.frame_count_hint() == 4);
  const std::vector<rw::Frame> b_frames = read_all(b);
  REQUIRE(b_frames.size() == 4);
  CHECK(b_frames[0].index == 0);  // file b_001.png is frame 0
  CHECK(b_frames[3].image.rgba == coded_frame(64, 48, 3).rgba);
}

TEST_CASE("a folder reads its images in name order", "[cpu][video]") {
  TempDir dir;
  const fs::path folder = dir.path / "shots";
  fs::create_directories(folder);
  // Unpadded numbers: plain string order would put frame10 before frame2.
  for (int i : {1, 2, 10}) rw::save_png((folder / ("frame" + std::to_string(i) + ".png")).string(), coded_frame(64, 48, i));
  rw::save_png((folder / ".frame0.png").string(), coded_frame(64, 48, 0));  // hidden: skipped
  std::ofstream((folder / "notes.txt").string()) << "not an image";
  rw::FrameSource source = rw::FrameSource::open(folder.string());
  CHECK(source.frame_count_hint() == 3);
  const std::vector<rw::Frame> frames = read_all(source);
  REQUIRE(frames.size() == 3);
  CHECK(frames[0].image.rgba == coded_frame(64, 48, 1).rgba);
  CHECK(frames[1].image.rgba == coded_frame(64, 48, 2).rgba);
  CHECK(frames[2].image.rgba == coded_frame(64, 48, 10).rgba);
  CHECK(frames[2].index == 2);
}

TEST_CASE("frame sources reject bad inputs with one line that names the file", "[cpu][video]") {
  TempDir dir;
  const auto open = [](const std::string& spec, rw::FrameSourceOptions options = {}) {
    return [spec, options] {
      rw::FrameSource source = rw::FrameSource::open(spec, {}, options);
      rw::Frame frame;
      while (source.next(frame)) {
      }
    };
  };

  const std::string missing = dir.file("missing.mp4");
  require_user_error(open(missing), missing, "No such file");

  const std::string text = dir.file("text.mp4");
  std::ofstream(text) << "this is not a video, just some text that goes on for a while\n";
  require_user_error(open(text), text, "not a");
  const std::string zero = dir.file("zero.mkv");
  std::ofstream{zero};
  require_user_error(open(zero), zero, "file is empty");

  const std::string png_as_mp4 = dir.file("still.mp4");
  rw::save_png(png_as_mp4, coded_frame(64, 48, 0));
  require_user_error(open(png_as_mp4), png_as_mp4, "not an MP4, MOV, AVI or MKV video");

  if (geteuid() != 0) {  // root reads anything
    const std::string locked = dir.file("locked.mkv");
    write_clip(locked, {});
    fs::permissions(locked, fs::perms::none);
    require_user_error(open(locked), locked, "cannot read");
  }

  const std::string audio = dir.file("audio.mkv");
  ClipSpec audio_spec;
  audio_spec.audio_only = true;
  audio_spec.frames = 4;
  write_clip(audio, audio_spec);
  require_user_error(open(audio), audio, "no video stream");

  // AVI: FFmpeg 5.1's Matroska muxer writes a broken file when given no frames.
  const std::string empty = dir.file("empty.avi");
  ClipSpec empty_spec;
  empty_spec.frames = 0;
  write_clip(empty, empty_spec);
  require_user_error(open(empty), empty, "no frames");

  rw::FrameSourceOptions small;
  small.limits.max_side = 32;
  const std::string video = dir.file("clip.mkv");
  write_clip(video, {});
  require_user_error(open(video, small), video, "64x48, over the limit of 32 pixels a side");
  small.limits = {};
  small.limits.max_pixels = 1000;
  require_user_error(open(video, small), video, "3072 pixels), over the limit of 1000 pixels");

  // Frame 9's packet cut in half: rawvideo knows exactly how many bytes a frame takes. MOV, as
  // AVI reads raw video by its fixed sample size and would not notice.
  const std::string cut = dir.file("cut.mov");
  ClipSpec cut_spec;
  cut_spec.codec = "rawvideo";
  cut_spec.pix_fmt = AV_PIX_FMT_BGR24;
  cut_spec.tamper = [](int i, AVPacket* p) {
    if (i == 9) p->size /= 2;
  };
  write_clip(cut, cut_spec);
  {
    rw::FrameSource source = rw::FrameSource::open(cut);
    rw::Frame frame;
    for (int i = 0; i < 9; ++i) REQUIRE(source.next(frame));
    require_user_error([&] { source.next(frame); }, cut, "cannot decode frame 9: Invalid argument (Invalid buffer size");
  }

  write_sequence(dir, "s%04d.png", 0, 3);
  rw::save_png(dir.file("s0003.png"), coded_frame(32, 32, 3));
  require_user_error(open(dir.file("s%04d.png")), dir.file("s0003.png"),
                     "frame 3 is 32x32, the first frame of the sequence (" + dir.file("s0000.png") + ") is 64x48");
  rw::FrameSourceOptions tiny;
  tiny.limits.max_side = 16;
  require_user_error(open(dir.file("s%04d.png"), tiny), dir.file("s0000.png"), "over the limit of 16 pixels a side");

  require_user_error(open(dir.file("none_%04d.png")), dir.file("none_%04d.png"), "no file matches the pattern");
  require_user_error(open(dir.file("bad_%s.png")), dir.file("bad_%s.png"), "one %d conversion");
  require_user_error(open(dir.file("two_%d_%d.png")), dir.file("two_%d_%d.png"), "has more");

  const fs::path no_images = dir.path / "no_images";
  fs::create_directories(no_images);
  std::ofstream((no_images / "readme.txt").string()) << "nothing to see";
  require_user_error(open(no_images.string()), no_images.string(), "no PNG or JPEG images");

  const std::string still = dir.file("s0000.png");
  require_user_error(open(still), still, "not a video (.mp4 .mov .avi .mkv)");

  rw::FrameSourceOptions no_rate;
  no_rate.sequence_fps = 0.0;
  require_user_error(open(dir.file("s%04d.png"), no_rate), dir.file("s%04d.png"), "not a positive number");
}

TEST_CASE("a frame source can be moved", "[cpu][video]") {
  TempDir dir;
  write_sequence(dir, "%02d.png", 0, 3);
  rw::FrameSource a = rw::FrameSource::open(dir.file("%02d.png"));
  rw::Frame frame;
  REQUIRE(a.next(frame));
  rw::FrameSource b = std::move(a);
  REQUIRE(b.next(frame));
  CHECK(frame.index == 1);
  CHECK(b.width() == 64);
}

TEST_CASE("decoding a long video keeps memory flat", "[cpu][video]") {
  TempDir dir;
  const std::string path = dir.file("long.mkv");
  ClipSpec spec;
  spec.width = 160;
  spec.height = 120;
  spec.frames = 300;
  write_clip(path, spec);
  // A frame is 75 KiB of RGBA: keeping one per frame would add 18 MiB between frame 50 and 300.
  // Resident memory: its peak (VmHWM) and the memory held after each frame (measured_memory.h:
  // under ASan the heap in use, and no peak).
  rw::FrameSource source = rw::FrameSource::open(path);
  rw::Frame frame;
  long peak_at_50 = -1, held_at_50 = -1, held_most = -1;
  int count = 0;
  while (source.next(frame)) {
    if (++count == 50) {
      peak_at_50 = rw::test::status_kib("VmHWM:");
      held_at_50 = rw::test::held_kib();
    }
    if (count >= 50) held_most = std::max(held_most, rw::test::held_kib());
  }
  REQUIRE(count == 300);
  REQUIRE(held_at_50 > 0);
  INFO("held after frame 50: " << held_at_50 << " KiB, at most after a later one: " << held_most << " KiB");
  CHECK(held_most - held_at_50 < 4096);
  if (!rw::test::kAddressSanitizer) CHECK(rw::test::status_kib("VmHWM:") - peak_at_50 < 4096);
}
