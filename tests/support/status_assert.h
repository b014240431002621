// is_ok(status) for EXPECT_TRUE/ASSERT_TRUE: a failure prints the status's message, where
// EXPECT_TRUE(s.ok()) would print only "false".
#pragma once
#include <gtest/gtest.h>

#include "mca/status.h"

namespace mca::test {

inline ::testing::AssertionResult is_ok(const Status& s) {
  if (s.ok()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "refused: " << s.message();
}

}  // namespace mca::test
