#include "video/frame_source.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "io/output_path.h"
#include "io/user_error.h"
#include "video/frame_reader.h"

namespace rw {
namespace {

bool has_video_extension(const std::string& spec) {
  const std::string ext = lower_extension(spec);
  return ext == ".mp4" || ext == ".mov" || ext == ".avi" || ext == ".mkv";
}

void check_request(const std::string& spec, const FrameRange& range, const FrameSourceOptions& options) {
  if (range.first < 0 || range.last < -1 || (range.last >= 0 && range.last < range.first)) {
    throw file_error(spec, range_text(range) + " is not a range of frames (first >= 0, last >= first or -1 for the end)");
  }
  if (!std::isfinite(options.sequence_fps) || options.sequence_fps <= 0.0) {
    throw file_error(spec, "a frame rate of " + std::to_string(options.sequence_fps) + " is not a positive number");
  }
}

}  // namespace

std::string range_text(const FrameRange& range) {
  return "frames " + std::to_string(range.first) + ".." + (range.last < 0 ? "end" : std::to_string(range.last));
}

std::string size_text(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

FrameSource FrameSource::open(const std::string& spec, const FrameRange& range, const FrameSourceOptions& options) {
  namespace fs = std::filesystem;
  check_request(spec, range, options);
  std::error_code ec;
  const fs::file_status status = fs::status(spec, ec);
  // An existing file wins over a pattern reading, so a video whose name holds a '%' still opens.
  if (fs::is_directory(status)) return FrameSource(open_folder(spec, range, options));
  if (!fs::exists(status) && has_pattern_conversion(spec)) return FrameSource(open_pattern(spec, range, options));
  if (has_video_extension(spec)) return FrameSource(open_video(spec, range, options));
  if (!fs::exists(status)) throw file_error(spec, "cannot read: No such file or directory");
  throw file_error(spec, "not a video (.mp4 .mov .avi .mkv), an image pattern like frames/%04d.png or a folder of images");
}

FrameSource::FrameSource(std::unique_ptr<FrameReader> reader) : reader_(std::move(reader)) {}
FrameSource::FrameSource(FrameSource&&) noexcept = default;
FrameSource& FrameSource::operator=(FrameSource&&) noexcept = default;
FrameSource::~FrameSource() = default;

const FrameReader& FrameSource::reader() const {
  if (!reader_) throw std::logic_error("FrameSource: used after being moved from");
  return *reader_;
}

bool FrameSource::next(Frame& out) {
  if (!reader_) throw std::logic_error("FrameSource: used after being moved from");
  return reader_->next(out);
}

int FrameSource::width() const { return reader().width; }
int FrameSource::height() const { return reader().height; }
double FrameSource::fps() const { return reader().fps; }
int FrameSource::frame_count_hint() const { return reader().frame_count_hint; }

}  // namespace rw
