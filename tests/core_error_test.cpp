#include <gtest/gtest.h>

#include <string>

#include "chiaro/core/error.h"

namespace chiaro {

// An embedded library must not abort its host: a broken invariant throws.
TEST(Error, CheckThrowsInternalErrorNamingBothValues) {
  const int a = 3, b = 2;
  try {
    CHIARO_CHECK_OP(a, <, b);
    FAIL() << "CHIARO_CHECK_OP did not throw";
  } catch (const InternalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("internal error: "), std::string::npos) << what;
    EXPECT_NE(what.find("core_error_test.cpp"), std::string::npos) << what;
    EXPECT_NE(what.find("a < b failed: 3 vs 2"), std::string::npos) << what;
  }
  EXPECT_THROW(CHIARO_CHECK(a == b), InternalError);
  EXPECT_NO_THROW(CHIARO_CHECK(a > b));
}

// InternalError is not a chiaro::Error: the CLI reports it as exit 1, not as bad input.
TEST(Error, InternalErrorIsNotAnInputError) {
  try {
    CHIARO_CHECK(false);
  } catch (const Error&) {
    FAIL() << "an internal error must not look like bad input";
  } catch (const std::logic_error&) {
  }
}

}  // namespace chiaro
