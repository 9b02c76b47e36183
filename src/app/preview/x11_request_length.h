#pragma once
// How long an X11 request of this process may be: the core protocol's own limit, whatever the
// server's BIG-REQUESTS allows (x11_request_length.cpp says why).
#include <cstdint>

namespace rw::app {

// The X11 requests are held to this many 4-byte words (the most a request may have without
// BIG-REQUESTS: 262,140 bytes).
inline constexpr uint32_t kX11RequestWords = 65535;

struct X11RequestLength {
  uint64_t queries = 0;       // calls of xcb_get_maximum_request_length, from any library
  uint32_t server_words = 0;  // what the server would take, at the last call
};
// What the process' X11 libraries asked so far: with none, the hold is not in effect (the
// executable did not export it, or nothing spoke X11).
X11RequestLength x11_request_length();

}  // namespace rw::app
