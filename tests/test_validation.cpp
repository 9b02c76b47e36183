// The synchronization-validation run of the suite (ROTOWARP_VALIDATION_FEATURES=sync) means
// something only if the layer's synchronization validation is really on: a fill and a copy of
// the same buffer without a barrier between them must be reported, and with one must not.
#include <catch2/catch.hpp>

#include "gpu/buffer.h"
#include "gpu/commands.h"
#include "gpu/context.h"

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

}  // namespace

TEST_CASE("validation: synchronization validation reports a missing barrier", "[gpu][validation]") {
  CHECK(messages_after(false) > 0);
  CHECK(messages_after(true) == 0);
}
