#pragma once
// Inside video/: what FrameSource delegates to, one implementation per kind of source.
#include <memory>
#include <string>
#include <vector>

#include "video/frame_source.h"

namespace rw {

class FrameReader {
 public:
  virtual ~FrameReader() = default;
  virtual bool next(Frame& out) = 0;

  int width = 0;
  int height = 0;
  double fps = 0.0;
  int frame_count_hint = -1;
};

// Each checks the range against what it finds and reads the range's first frame before
// returning. The range has been checked for being non-empty and non-negative.
std::unique_ptr<FrameReader> open_video(const std::string& path, const FrameRange& range,
                                        const FrameSourceOptions& options);
std::unique_ptr<FrameReader> open_pattern(const std::string& pattern, const FrameRange& range,
                                          const FrameSourceOptions& options);
std::unique_ptr<FrameReader> open_folder(const std::string& folder, const FrameRange& range,
                                         const FrameSourceOptions& options);

// Whether spec holds a printf conversion (a '%' not doubled), i.e. is meant as a pattern.
bool has_pattern_conversion(const std::string& spec);

// "frames 3..9", "frames 3..end": how messages name a range.
std::string range_text(const FrameRange& range);

// "WxH"
std::string size_text(int width, int height);

}  // namespace rw
