// The suite's runs with the layer's extra checks (ROTOWARP_VALIDATION_FEATURES=sync or gpu)
// mean something only if those checks are really on:
// - synchronization validation: a fill and a copy of the same buffer without a barrier between
//   them must be reported, and with one must not;
// - GPU-assisted validation: a kernel reading past the end of its buffer must be reported, and
//   the same kernel reading within it must not.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "gpu/buffer.h"
#include "gpu/commands.h"
#include "gpu/context.h"
#include "gpu/pipeline.h"
#include "reach_past_end.spv.h"

using namespace rw;

namespace {

int messages_after(bool with_barrier) {
  gpu::ContextOptions o;
  o.validation = true;
  o.sync_validation = true;
  const gpu::Context ctx(o);
  gpu::Buffer a(ctx, 4096), b(ctx, 4096);
  gpu::Commands cmd(ctx);
  cmd.fill(a, 7);
  if (with_barrier) cmd.barrier();
  cmd.copy(a, b, 4096);  // reads what the fill wrote
  cmd.submit_and_wait();
  return ctx.validation_messages();
}

// Runs tests/shaders/reach_past_end.comp on 256 words, reading `reach` words further on, with
// GPU-assisted validation asked for by the option or, as the suite's run asks, by the
// environment.
enum class Ask { Option, Environment };
int messages_reading(uint32_t reach, Ask ask) {
  gpu::ContextOptions o;
  o.validation = true;
  o.gpu_assisted_validation = ask == Ask::Option;
  const char* before = std::getenv("ROTOWARP_VALIDATION_FEATURES");
  const std::string saved = before ? before : "";
  if (ask == Ask::Environment) setenv("ROTOWARP_VALIDATION_FEATURES", "gpu", 1);
  const gpu::Context ctx(o);
  if (ask == Ask::Environment) {
    if (before)
      setenv("ROTOWARP_VALIDATION_FEATURES", saved.c_str(), 1);
    else
      unsetenv("ROTOWARP_VALIDATION_FEATURES");
  }
  constexpr uint32_t kWords = 256;
  gpu::Buffer src(ctx, kWords * 4), dst(ctx, kWords * 4);
  std::vector<uint32_t> words(kWords);
  for (uint32_t i = 0; i < kWords; ++i) words[i] = i * 3 + 1;
  src.upload(ctx, words.data(), kWords * 4);
  gpu::Pipeline pipe(ctx, {.name = "reach_past_end", .spirv = reach_past_end_spv, .buffers = 2, .push_size = 8});
  gpu::DescriptorSet set = pipe.bind({&src, &dst});
  struct {
    uint32_t n, reach;
  } push{kWords, reach};
  gpu::Commands cmd(ctx);
  cmd.dispatch(pipe, set, push, kWords);
  cmd.submit_and_wait();
  // The kernel did its work: the reads that were in bounds arrived.
  std::vector<uint32_t> got(kWords);
  dst.download(ctx, got.data(), kWords * 4);
  CHECK(got[0] == words[reach]);
  return ctx.validation_messages();
}

}  // namespace

TEST_CASE("validation: synchronization validation reports a missing barrier", "[gpu][validation]") {
  CHECK(messages_after(false) > 0);
  CHECK(messages_after(true) == 0);
}

TEST_CASE("validation: GPU-assisted validation reports a kernel reading past its buffer", "[gpu][validation]") {
  for (const Ask ask : {Ask::Option, Ask::Environment}) {
    CHECK(messages_reading(0, ask) == 0);
    // Every invocation writes within dst: only the reads of src run past its end, by 16 words.
    CHECK(messages_reading(16, ask) > 0);
  }
}
