#include "app/preview/playback_cache.h"

#include <algorithm>

namespace rw::app {

void PlaybackCache::made_from(int generation, uint64_t revision) {
  if (generation == generation_ && revision == revision_) return;
  frames_.clear();
  bytes_ = 0;
  generation_ = generation;
  revision_ = revision;
}

const Image* PlaybackCache::find(int frame) const {
  const auto it = frames_.find(frame);
  return it == frames_.end() ? nullptr : &it->second;
}

const Image* PlaybackCache::keep(int frame, Image image) {
  if (full_for(image)) return nullptr;
  bytes_ += image.rgba.size();
  Image& kept = frames_[frame];
  bytes_ -= kept.rgba.size();  // an image already there (none in the preview's use)
  kept = std::move(image);
  return &kept;
}

int PlaybackCache::first_missing(int first, int count, int frames, size_t frame_bytes) const {
  if (frames <= 0) return -1;
  size_t room = budget_ > bytes_ ? (budget_ - bytes_) / std::max<size_t>(1, frame_bytes) : 0;
  for (int k = 0; k < std::min(count, frames); ++k) {
    const int f = (first + k) % frames;
    if (frames_.count(f)) continue;
    if (room == 0) return -1;
    return f;
  }
  return -1;
}

}  // namespace rw::app
