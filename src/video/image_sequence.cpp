// Image sequences: a printf pattern or a folder, both read one file per frame with load_image.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>

#include "io/output_path.h"
#include "io/user_error.h"
#include "video/frame_reader.h"

namespace rw {
namespace {

namespace fs = std::filesystem;

// One %d conversion (with optional zero flag and width) between literal text. Parsed by hand and
// formatted by hand: the pattern comes from the user, and handing it to printf would let a '%s'
// or '%n' in it read or write arbitrary memory.
struct Pattern {
  std::string prefix, suffix;
  bool zero_pad = false;
  int width = 0;

  std::string name(int number) const {
    std::string digits = std::to_string(number);
    if (int(digits.size()) < width) digits.insert(0, std::size_t(width) - digits.size(), zero_pad ? '0' : ' ');
    return prefix + digits + suffix;
  }
};

Pattern parse_pattern(const std::string& spec) {
  Pattern p;
  std::string* text = &p.prefix;
  bool seen = false;
  for (std::size_t i = 0; i < spec.size(); ++i) {
    if (spec[i] != '%') {
      *text += spec[i];
      continue;
    }
    if (i + 1 < spec.size() && spec[i + 1] == '%') {
      *text += '%';
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    const bool zero = j < spec.size() && spec[j] == '0';
    if (zero) ++j;
    int width = 0;
    while (j < spec.size() && std::isdigit(static_cast<unsigned char>(spec[j])) && width < 100) {
      width = width * 10 + (spec[j++] - '0');
    }
    if (j >= spec.size() || spec[j] != 'd' || width > 9) {
      throw file_error(spec, "a pattern takes one %d conversion such as %04d (write %% for a literal '%')");
    }
    if (seen) throw file_error(spec, "a pattern takes one %d conversion, this one has more");
    seen = true;
    p.zero_pad = zero;
    p.width = width;
    text = &p.suffix;
    i = j;
  }
  return p;
}

bool is_file(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

bool has_image_extension(const fs::path& path) {
  const std::string ext = lower_extension(path.string());
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

// Name order with digit runs compared as numbers, so frame2.png comes before frame10.png when the
// numbers are not zero-padded; for padded names it is plain name order.
bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  const auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      std::size_t ei = i, ej = j;
      while (ei < a.size() && digit(a[ei])) ++ei;
      while (ej < b.size() && digit(b[ej])) ++ej;
      std::size_t si = i, sj = j;  // the runs without their leading zeros
      while (si + 1 < ei && a[si] == '0') ++si;
      while (sj + 1 < ej && b[sj] == '0') ++sj;
      const std::string_view ra(a.data() + si, ei - si), rb(b.data() + sj, ej - sj);
      if (ra.size() != rb.size()) return ra.size() < rb.size();
      if (ra != rb) return ra < rb;
      i = ei;
      j = ej;
      continue;
    }
    if (a[i] != b[j]) return a[i] < b[j];
    ++i;
    ++j;
  }
  if (a.size() - i != b.size() - j) return a.size() - i < b.size() - j;
  return a < b;  // equal up to zero padding: any fixed order
}

class ImageSequence final : public FrameReader {
 public:
  ImageSequence(const std::string& spec, std::vector<std::string> files, const FrameRange& range,
                const FrameSourceOptions& options)
      : files_(std::move(files)), limits_(options.limits) {
    const int count = int(files_.size());
    if (range.first >= count) {
      throw file_error(spec, range_text(range) + " starts past the last frame, " + std::to_string(count - 1) +
                                 " (the sequence has " + std::to_string(count) + " frames)");
    }
    next_ = range.first;
    end_ = range.last < 0 ? count : std::min(count, range.last + 1);
    fps = options.sequence_fps;
    frame_count_hint = end_ - next_;

    // The first frame sets the size every other frame must have.
    pending_.index = next_;
    first_path_ = files_[std::size_t(next_)];
    pending_.image = load_image(first_path_, limits_);
    width = pending_.image.width;
    height = pending_.image.height;
    ++next_;
    has_pending_ = true;
  }

  bool next(Frame& out) override {
    if (has_pending_) {
      out = std::move(pending_);
      has_pending_ = false;
      return true;
    }
    if (next_ >= end_) return false;
    const std::string& path = files_[std::size_t(next_)];
    Image image = load_image(path, limits_);
    if (image.width != width || image.height != height) {
      throw file_error(path, "frame " + std::to_string(next_) + " is " + size_text(image.width, image.height) +
                                 ", the first frame of the sequence (" + first_path_ + ") is " + size_text(width, height));
    }
    out.index = next_++;
    out.image = std::move(image);
    return true;
  }

 private:
  std::vector<std::string> files_;
  std::string first_path_;
  ImageLimits limits_;
  int next_ = 0, end_ = 0;
  Frame pending_;
  bool has_pending_ = false;
};

}  // namespace

bool has_pattern_conversion(const std::string& spec) {
  for (std::size_t i = 0; i < spec.size(); ++i) {
    if (spec[i] != '%') continue;
    if (i + 1 < spec.size() && spec[i + 1] == '%') {
      ++i;
      continue;
    }
    return true;
  }
  return false;
}

std::unique_ptr<FrameReader> open_pattern(const std::string& spec, const FrameRange& range,
                                          const FrameSourceOptions& options) {
  const Pattern pattern = parse_pattern(spec);
  // Numbering starts at 0 or 1 in every tool we know of (ffmpeg, Blender, After Effects).
  std::optional<int> start;
  for (int s : {0, 1}) {
    if (is_file(pattern.name(s))) {
      start = s;
      break;
    }
  }
  if (!start) {
    throw file_error(spec, "no file matches the pattern (tried " + pattern.name(0) + " and " + pattern.name(1) + ")");
  }
  // Only as far as the range reaches: a long sequence cut short by --last costs no more lookups.
  std::vector<std::string> files;
  while (range.last < 0 || int(files.size()) <= range.last) {
    std::string name = pattern.name(*start + int(files.size()));
    if (!is_file(name)) break;
    files.push_back(std::move(name));
  }
  return std::make_unique<ImageSequence>(spec, std::move(files), range, options);
}

std::unique_ptr<FrameReader> open_folder(const std::string& folder, const FrameRange& range,
                                         const FrameSourceOptions& options) {
  std::error_code ec;
  fs::directory_iterator it(folder, ec);
  if (ec) throw file_error(folder, "cannot read the folder: " + ec.message());
  std::vector<std::string> files;
  for (const fs::directory_entry& entry : it) {
    const fs::path& path = entry.path();
    // Hidden files include the "._name.png" resource forks macOS leaves beside copied images.
    if (path.filename().string().starts_with('.') || !has_image_extension(path)) continue;
    if (!entry.is_regular_file(ec)) continue;
    files.push_back(path.string());
  }
  if (files.empty()) throw file_error(folder, "no PNG or JPEG images in this folder");
  std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
    return natural_less(fs::path(a).filename().string(), fs::path(b).filename().string());
  });
  return std::make_unique<ImageSequence>(folder, std::move(files), range, options);
}

}  // namespace rw
