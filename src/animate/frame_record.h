#pragma once
// What a folder render records of each frame it finished, so that `animate --resume` can skip
// it: a small JSON file per frame in DIR/.rotowarp/ (one file each rather than one shared
// manifest, so that shards rendering into the same folder at once never write the same file).
// A frame counts as done when its record names the recipe this run would render it from and
// the PNG on disk still has the bytes recorded; anything else is rendered again.
#include <cstdint>
#include <span>
#include <string>

#include <glm/vec2.hpp>

namespace rw {

// A 128-bit hash (XXH3, libxxhash) of everything a frame is made from, fed in order.
class RecipeHash {
 public:
  RecipeHash();
  ~RecipeHash();
  RecipeHash(const RecipeHash&);
  RecipeHash& operator=(const RecipeHash&);

  void add(std::span<const uint8_t> bytes);
  void add(const std::string& text);
  void add(double v);
  void add(int64_t v);
  void add(glm::dvec2 p) {
    add(p.x);
    add(p.y);
  }
  std::string hex() const;  // 32 hex digits

 private:
  struct State;
  State* s_;
};

// DIR/000123.png and DIR/.rotowarp/000123.json.
std::string frame_png_path(const std::string& dir, int frame);
// DIR/000123.flo: a frame's field (`animate --flow-out`).
std::string frame_flo_path(const std::string& dir, int frame);
std::string frame_record_path(const std::string& dir, int frame);

// True when the frame's record holds `recipe` and its PNG has the recorded size and hash.
bool frame_is_done(const std::string& dir, int frame, const std::string& recipe);

// Records the frame's PNG (already in place) as made from `recipe`, atomically.
void record_frame(const std::string& dir, int frame, const std::string& recipe);

// Removes temporary files that a killed render left in DIR and DIR/.rotowarp (".NAME.tmpPID"
// of io/atomic_file.h, for PIDs no longer running); returns how many.
int remove_stale_temporaries(const std::string& dir);

}  // namespace rw
