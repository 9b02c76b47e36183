#version 450
// For the GPU-assisted validation test alone (tests/test_validation.cpp): copies src[i + reach]
// to dst[i], so a reach above 0 reads past the end of src. Under GPU-assisted validation the
// layer's instrumentation checks the read and skips it; the test never runs it otherwise.
layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z_id = 2) in;
layout(std430, set = 0, binding = 0) readonly buffer Src { uint v[]; } src;
layout(std430, set = 0, binding = 1) writeonly buffer Dst { uint v[]; } dst;
layout(push_constant) uniform Push { uint n; uint reach; } p;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= p.n) return;
  dst.v[i] = src.v[i + p.reach];
}
