#pragma once
// CPU reference of shaders/warp.comp: the simplest loops with the same float arithmetic.
#include "image/image.h"
#include "solve/field.h"

namespace rw {

// out(q) = in(q + Δ(q)) for every pixel q of an out_w × out_h image; bilinear, clamped.
Image warp_ref(const Image& in, const Field& field, int out_w, int out_h);

}  // namespace rw
