// libFuzzer target for .flo (image/flo.h), two ways per input:
//  1. read_flo on the bytes as a file: a UserError, or a flow that write_flo writes back to the
//     same bytes;
//  2. write_flo of a flow made from the bytes (the first two give a width and height, the rest
//     the floats), then read_flo: the same size and bit-identical floats (NaNs included).
// Expected rejections: rw::UserError from the reader, std::invalid_argument from the writer for
// sizes it documents as refused. Anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_input_file.h"
#include "image/flo.h"
#include "io/user_error.h"

namespace {

std::vector<uint8_t> read_back(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void read_arbitrary(const uint8_t* data, std::size_t size) {
  static const std::string in_path = rw::fuzz::scratch_path("flo-in") + ".flo";
  static const std::string out_path = rw::fuzz::scratch_path("flo-out") + ".flo";
  rw::fuzz::write_bytes(in_path, data, size);
  int w = 0, h = 0;
  std::vector<float> uv;
  try {
    uv = rw::read_flo(in_path, w, h);
  } catch (const rw::UserError&) {
    std::remove(in_path.c_str());
    return;
  }
  std::remove(in_path.c_str());
  // What the reader accepted, the writer must accept and write byte for byte.
  rw::write_flo(out_path, w, h, uv);
  const std::vector<uint8_t> written = read_back(out_path);
  std::remove(out_path.c_str());
  rw::fuzz::require(written.size() == size && std::memcmp(written.data(), data, size) == 0);
}

void round_trip(const uint8_t* data, std::size_t size) {
  if (size < 2) return;
  // Sizes 0..32 a side, so that 0 (refused by write_flo) is reached as well as real flows.
  const int w = data[0] % 33, h = data[1] % 33;
  const uint8_t* rest = data + 2;
  const std::size_t rest_floats = (size - 2) / 4;
  std::vector<float> uv(std::size_t(w) * std::size_t(h) * 2);
  for (std::size_t i = 0; i < uv.size() && rest_floats > 0; ++i) {
    std::memcpy(&uv[i], rest + 4 * (i % rest_floats), 4);
  }
  // A uv of the wrong length is the writer's other documented refusal.
  if (rest_floats % 7 == 3 && !uv.empty()) uv.pop_back();
  static const std::string path = rw::fuzz::scratch_path("flo-rt") + ".flo";
  try {
    rw::write_flo(path, w, h, uv);
  } catch (const std::invalid_argument&) {
    return;
  }
  int rw_ = 0, rh = 0;
  const std::vector<float> back = rw::read_flo(path, rw_, rh);
  std::remove(path.c_str());
  rw::fuzz::require(rw_ == w && rh == h && back.size() == uv.size() &&
                    std::memcmp(back.data(), uv.data(), uv.size() * 4) == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  read_arbitrary(data, size);
  round_trip(data, size);
  return 0;
}
