#pragma once
// The driving video as a stream of 8-bit RGBA frames, whatever it came as: a video file, a
// numbered image sequence or a folder of images. Frames are decoded one at a time as they are
// asked for, so memory stays flat however long the video is.
#include <memory>
#include <string>

#include "image/image.h"
#include "image/image_io.h"

namespace rw {

struct Frame {
  int index = 0;  // counted from 0 in source order, whatever numbers the files carry
  Image image;
};

// Inclusive; last = -1 runs to the end.
struct FrameRange {
  int first = 0;
  int last = -1;
};

struct FrameSourceOptions {
  // An image sequence carries no frame rate of its own; a video's own rate always wins.
  double sequence_fps = 25.0;
  // Checked against the size the file declares, before a frame is decoded or allocated.
  ImageLimits limits = ImageLimits::process_default();
};

class FrameReader;  // one per kind of source, in video/frame_reader.h

class FrameSource {
 public:
  // spec is one of
  //   - a video file (.mp4 .mov .avi .mkv, any case), decoded with FFmpeg;
  //   - a printf pattern with one %d (%04d, ...), e.g. frames/%04d.png: the first file is number
  //     0 or 1, the sequence runs while the numbers are consecutive;
  //   - a folder: its PNG and JPEG files in name order (digit runs compared as numbers).
  // Opening reads the first frame of the range, so a source that opens yields at least one
  // frame, and its size is known. Every problem with the input is a UserError of one line that
  // starts with the file.
  static FrameSource open(const std::string& spec, const FrameRange& range = {},
                          const FrameSourceOptions& options = {});

  FrameSource(FrameSource&&) noexcept;
  FrameSource& operator=(FrameSource&&) noexcept;
  ~FrameSource();

  // The next frame of the range into out (out's pixel buffer is reused when the size matches);
  // false after the last one.
  bool next(Frame& out);

  int width() const;
  int height() const;
  double fps() const;
  // How many frames next() will yield: exact for sequences, the container's count or an estimate
  // from its duration for a video; -1 when the container says nothing.
  int frame_count_hint() const;

 private:
  explicit FrameSource(std::unique_ptr<FrameReader> reader);
  const FrameReader& reader() const;

  std::unique_ptr<FrameReader> reader_;
};

}  // namespace rw
