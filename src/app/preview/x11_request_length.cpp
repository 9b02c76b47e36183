// Holds every X11 request of this process to the core protocol's length, 256 KiB: this file
// defines xcb_get_maximum_request_length, and the executable exports it (CMakeLists.txt), so that
// the libraries' calls come here before libxcb.
//
// Why: lavapipe presents to an X server without DRI3 (Xvfb: CI, headless pipelines) by PutImage
// through the socket (Mesa 22.3, x11_present_to_x11_sw), in requests as long as
// xcb_get_maximum_request_length allows. With BIG-REQUESTS that is 16 MiB, so a whole frame of
// the fitted 1568×756 window went as one request of 4.7 MB. The X server reads a request whole
// into a buffer of its size, and under Xvfb that buffer was fresh memory every frame: 1120 page
// faults a frame (one per 4 KiB page of the request; perf stat), 27 ms of Xvfb's CPU a frame (a
// third of it in those faults, a third copying out of the socket; perf), and vkQueuePresentKHR
// waited 15–19 ms on it. Xlib's own XPutImage sends at most
// 256 KiB a request (PutImage.c): the same frame costs Xvfb 1.9 ms and 52 faults so (measured by
// a throwaway Xlib client, 300 frames). Held to 256 KiB, Mesa splits its PutImage by rows the same
// way (41 rows of the fitted window a request), and the preview's frame rate went from 26–32 to
// 63–75 fps (--stats, 300 frames of the demo's motion). Presenting the same pixels: only the
// number of requests changes.
//
// Everything else that speaks X11 here is GLFW through Xlib, which splits its own requests by the
// length it is told, as it does for a server without BIG-REQUESTS.
#include "app/preview/x11_request_length.h"

#include <dlfcn.h>
#include <xcb/xcb.h>

#include <algorithm>
#include <atomic>

namespace rw::app {
namespace {

std::atomic<uint64_t> queries{0};
std::atomic<uint32_t> server_words{0};

}  // namespace

X11RequestLength x11_request_length() { return {queries.load(), server_words.load()}; }

}  // namespace rw::app

extern "C" uint32_t xcb_get_maximum_request_length(xcb_connection_t* c) {
  using Fn = uint32_t (*)(xcb_connection_t*);
  // libxcb's own, the next definition after this executable's.
  static const Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "xcb_get_maximum_request_length"));
  const uint32_t server = real ? real(c) : rw::app::kX11RequestWords;
  rw::app::server_words.store(server);
  rw::app::queries.fetch_add(1);
  return std::min(server, rw::app::kX11RequestWords);
}
