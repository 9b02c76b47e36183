#pragma once
// The figure of the thesis' chapter 7 as a contact sheet: for chosen frames, a row of driver
// frames with their tracked curves, a row of the target with the curves made for it, and a row
// of the animated frames. Each picture is shrunk to one row height as it comes in, so an 8K
// render keeps only small copies.
#include <vector>

#include "drawing/drawing.h"
#include "image/image.h"

namespace rw {

// `count` frames spread evenly over [first, last], both ends included (fewer when the range is
// shorter).
std::vector<int> evenly_spaced_frames(int first, int last, int count = 6);

// A copy of `image` resized (stb_image_resize, linear light) to height h, width in proportion.
Image shrink_to_height(const Image& image, int h);

class ContactSheet {
 public:
  explicit ContactSheet(int row_height = 180) : row_height_(row_height) {}

  // One column: the driver frame (nullptr when the driver is a motion: a gray canvas of
  // driver_w × driver_h) with `driver_curves`, the target with `target_curves`, the animated frame.
  void add_column(const Image* driver, int driver_w, int driver_h, const std::vector<Curve>& driver_curves,
                  const Image& target, const std::vector<Curve>& target_curves, const Image& animated);

  bool empty() const { return columns_.empty(); }
  Image compose() const;

 private:
  struct Column {
    Image rows[3];
  };
  int row_height_;
  std::vector<Column> columns_;
};

}  // namespace rw
