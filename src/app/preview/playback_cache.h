#pragma once
// The frames the preview plays, each rendered once as `animate` renders it (FrameRenderer::render:
// the frame's own grid, cold, the fold guard) and kept, so that playing shows what `animate` will
// write and, once rendered, plays at the window's rate rather than the solve's. A new renderer
// (files loaded) or an edit of the target drawing drops them all. Frames past the memory budget
// are not kept: they are rendered again each time they are played.
#include <cstddef>
#include <cstdint>
#include <map>

#include "image/image.h"

namespace rw::app {

class PlaybackCache {
 public:
  explicit PlaybackCache(size_t budget_bytes = size_t(2) << 30) : budget_(budget_bytes) {}

  // Drops every frame when what they were rendered from changed.
  void made_from(int generation, uint64_t revision);
  const Image* find(int frame) const;
  // Keeps `image` for `frame` if the budget allows; the kept image, or nullptr.
  const Image* keep(int frame, Image image);
  bool full_for(const Image& image) const { return bytes_ + image.rgba.size() > budget_; }
  // The first of `count` frames from `first` on (wrapping round `frames`) not yet kept, or -1;
  // frames that would not fit the budget count as kept (they are rendered when played).
  int first_missing(int first, int count, int frames, size_t frame_bytes) const;
  size_t size() const { return frames_.size(); }

 private:
  size_t budget_, bytes_ = 0;
  int generation_ = -1;
  uint64_t revision_ = ~0ull;
  std::map<int, Image> frames_;
};

}  // namespace rw::app
