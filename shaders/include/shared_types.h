// Lets a push-constant struct be written once and included by GLSL and C++ alike
// (STYLE.md, 2). GLSL sees plain int/uint/float; C++ sees the same fixed-width types.
#ifndef ROTOWARP_SHARED_TYPES_H
#define ROTOWARP_SHARED_TYPES_H
#ifdef __cplusplus
#include <cstddef>
#include <cstdint>
namespace rw::gpu::glsl {
using uint = uint32_t;
}
#define RW_GLSL_NAMESPACE_BEGIN namespace rw::gpu::glsl {
#define RW_GLSL_NAMESPACE_END }
#else
#define RW_GLSL_NAMESPACE_BEGIN
#define RW_GLSL_NAMESPACE_END
#endif
#endif
