// mca::Status and mca::Result<T>: ok and error states, messages, value access.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <type_traits>

#include "mca/status.h"

using namespace mca;

namespace {
Status check_positive(int v) {
  if (v <= 0) return Status::error("value " + std::to_string(v) + " must be positive");
  return {};
}
Result<int> half(int v) {
  if (v % 2 != 0) return Status::error("odd: " + std::to_string(v));
  return v / 2;
}
Result<int> quarter(int v) {
  Result<int> h = half(v);
  if (!h) return h.status();  // passes the error on unchanged
  return half(*h);
}
}  // namespace

TEST(Status, DefaultIsOkWithoutMessage) {
  Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_TRUE(static_cast<bool>(s));
  EXPECT_EQ(s.message(), "");
  EXPECT_TRUE(check_positive(3).ok());
}

TEST(Status, ErrorCarriesItsMessage) {
  Status s = check_positive(-2);
  EXPECT_FALSE(s.ok());
  EXPECT_FALSE(static_cast<bool>(s));
  EXPECT_EQ(s.message(), "value -2 must be positive");
  Status copy = s;
  EXPECT_FALSE(copy.ok());
  EXPECT_EQ(copy.message(), s.message());
}

TEST(Status, EmptyMessageIsStillAnError) {
  Status s = Status::error("");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "");
}

TEST(Status, BoolConversionIsExplicitOnly) {
  static_assert(!std::is_convertible_v<Status, bool>, "no implicit bool");
  static_assert(std::is_constructible_v<bool, Status>, "explicit bool");
  static_assert(!std::is_convertible_v<std::string, Status>, "a string is not a Status");
  SUCCEED();
}

TEST(Result, HoldsAValue) {
  Result<int> r = half(8);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(static_cast<bool>(r));
  EXPECT_EQ(*r, 4);
  EXPECT_EQ(r.value(), 4);
  EXPECT_TRUE(r.status().ok());
  EXPECT_EQ(r.message(), "");
  EXPECT_EQ(quarter(8).value(), 2);
}

TEST(Result, HoldsAnErrorAndItsMessage) {
  Result<int> r = half(7);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(static_cast<bool>(r));
  EXPECT_EQ(r.message(), "odd: 7");
  EXPECT_EQ(r.status().message(), "odd: 7");
  EXPECT_EQ(r.value_or(-1), -1);
  Result<int> q = quarter(6);  // 6 / 2 = 3 is odd
  EXPECT_FALSE(q.ok());
  EXPECT_EQ(q.message(), "odd: 3");
}

TEST(Result, ValueOfAnErrorThrowsWithTheMessage) {
  Result<int> r = half(5);
  try {
    (void)r.value();
    FAIL() << "value() of an error must throw";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("odd: 5"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)*r, std::logic_error);
}

TEST(Result, MadeFromAnOkStatusIsAProgrammingError) {
  EXPECT_THROW(Result<int>{Status()}, std::logic_error);
}

TEST(Result, StringValuesAndMoveOnlyTypes) {
  Result<std::string> s = std::string("text");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->size(), 4u);
  Result<std::string> e = Status::error("none");
  EXPECT_EQ(e.value_or("fallback"), "fallback");
  Result<std::unique_ptr<int>> p = std::make_unique<int>(7);
  ASSERT_TRUE(p.ok());
  std::unique_ptr<int> taken = std::move(p).value();
  ASSERT_TRUE(taken);
  EXPECT_EQ(*taken, 7);
}
