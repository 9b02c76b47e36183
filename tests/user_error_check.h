#pragma once
// The one way a bad input must fail: a UserError of one line that starts with the file and
// says what is wrong.
#include <catch2/catch.hpp>

#include <exception>
#include <functional>
#include <string>

#include "io/user_error.h"

namespace rw::test {

inline void require_user_error(const std::function<void()>& f, const std::string& file, const std::string& what) {
  using Catch::Matchers::Contains;
  using Catch::Matchers::StartsWith;
  try {
    f();
  } catch (const rw::UserError& e) {
    const std::string message = e.what();
    INFO(message);
    CHECK_THAT(message, StartsWith(file + ": ") && Contains(what));
    CHECK(message.find('\n') == std::string::npos);
    return;
  } catch (const std::exception& e) {
    FAIL("expected a UserError, got: " << e.what());
  }
  FAIL("expected a UserError about " << file << ": " << what);
}

}  // namespace rw::test
