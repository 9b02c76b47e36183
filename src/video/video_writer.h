#pragma once
// Writes 8-bit RGBA frames as an MP4 video that common players open: H.264 (libx264 through
// libavcodec) when this FFmpeg has it at run time, otherwise MPEG-4 Part 2 (FFmpeg's own mpeg4
// encoder); pixel format yuv420p, BT.601 limited range, tagged as such.
//
// The file is written under a temporary name beside the final one (".<name>.tmp<pid>") and
// renamed into place by close(), so a crash or an error never leaves a file under the final
// name; a writer destroyed without close() removes its temporary file.
//
// Odd sizes: yuv420p (and x264) need even sides, so a frame with an odd width or height is padded
// by one column / row repeating its last one; the video is then encoded_width() x
// encoded_height() (e.g. 65x49 becomes 66x50), and the extra column / row is a copy of the edge.
#include <memory>
#include <string>

#include "image/image.h"

namespace rw {

struct VideoWriterOptions {
  // false: use the mpeg4 encoder even when libx264 is there (tests exercise the fallback).
  bool prefer_h264 = true;
};

class VideoWriter {
 public:
  // path must end in .mp4 (any case) and its folder must exist; width, height > 0; fps > 0
  // (stored as a rational, e.g. 29.97 -> 30000/1001, which is the stream's time base: one tick a
  // frame). Problems are UserErrors of one line that start with path.
  static VideoWriter open(const std::string& path, int width, int height, double fps,
                          const VideoWriterOptions& options = {});

  VideoWriter(VideoWriter&&) noexcept;
  VideoWriter& operator=(VideoWriter&&) noexcept;  // a writer replaced without close() is discarded
  ~VideoWriter();  // without close(): the temporary file is removed, nothing reaches path

  // The next frame; it must be width() x height(). UserError (naming the file) on a wrong size or
  // an encoder failure; after a failure the writer can only be destroyed.
  void write(const Image& rgba);

  // Flushes the encoder, finishes the container and renames the file into place. A second call
  // does nothing. On failure the temporary file is removed and a UserError is thrown.
  void close();

  // "libx264" or "mpeg4": the encoder actually used.
  std::string codec_name() const;
  int width() const;  // as given to open()
  int height() const;
  int encoded_width() const;  // rounded up to even
  int encoded_height() const;
  int frames_written() const;

 private:
  struct Impl;
  explicit VideoWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rw
