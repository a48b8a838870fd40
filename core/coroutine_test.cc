#include "core/coroutine.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace vrg {
namespace {

TEST(Coroutine, YieldsInOrderThenEnds) {
  Coroutine<int> co([](const Coroutine<int>::Yield& yield) -> Status {
    for (int i = 0; i < 5; ++i) VRG_RETURN_IF_ERROR(yield(i * i));
    return Status::Ok();
  });
  std::vector<int> got;
  for (;;) {
    StatusOr<std::optional<int>> v = co.Next();
    ASSERT_TRUE(v.ok()) << v.status().ToString();
    if (!*v) break;
    got.push_back(**v);
  }
  EXPECT_EQ(got, (std::vector<int>{0, 1, 4, 9, 16}));
  StatusOr<std::optional<int>> again = co.Next();
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(*again) << "an ended body stays ended";
}

// The body reads what the caller changes between turns, and sees each change exactly once: the
// two sides never run at once.
TEST(Coroutine, BodyReadsCallerStateBetweenTurns) {
  int64_t shared = 0;
  Coroutine<int64_t> co([&](const Coroutine<int64_t>::Yield& yield) -> Status {
    for (int k = 0; k < 20000; ++k) VRG_RETURN_IF_ERROR(yield(shared * 2 + 1));
    return Status::Ok();
  });
  for (int64_t k = 0; k < 20000; ++k) {
    StatusOr<std::optional<int64_t>> v = co.Next();
    ASSERT_TRUE(v.ok() && *v);
    ASSERT_EQ(**v, 2 * k + 1) << "turn " << k;
    shared = k + 1;  // the body reads this on its next turn
  }
}

TEST(Coroutine, ErrorsReachTheCallerOnce) {
  Coroutine<int> co([](const Coroutine<int>::Yield& yield) -> Status {
    VRG_RETURN_IF_ERROR(yield(7));
    return Status::DataLoss("broken at the second value");
  });
  StatusOr<std::optional<int>> first = co.Next();
  ASSERT_TRUE(first.ok() && *first);
  EXPECT_EQ(**first, 7);
  StatusOr<std::optional<int>> second = co.Next();
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(second.status().message(), "broken at the second value");
  StatusOr<std::optional<int>> third = co.Next();
  ASSERT_TRUE(third.ok());
  EXPECT_FALSE(*third);
}

TEST(Coroutine, ExceptionsBecomeErrors) {
  Coroutine<int> co(
      [](const Coroutine<int>::Yield&) -> Status { throw std::runtime_error("out of range"); });
  StatusOr<std::optional<int>> v = co.Next();
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.status().code(), StatusCode::kInternal);
  EXPECT_NE(v.status().message().find("out of range"), std::string::npos);
}

// A caller that stops early cancels the body: its pending yield fails, it returns, and the
// destructor joins it (a body that ignores the failure and yields again fails again at once).
TEST(Coroutine, DestroyingMidwayCancelsTheBody) {
  int yields_failed = 0;
  bool returned = false;
  {
    Coroutine<int> co([&](const Coroutine<int>::Yield& yield) -> Status {
      for (int i = 0;; ++i) {
        if (!yield(i).ok()) {
          ++yields_failed;
          if (!yield(i).ok()) ++yields_failed;
          returned = true;
          return Status::Ok();
        }
      }
    });
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(co.Next().ok());
  }
  EXPECT_TRUE(returned);
  EXPECT_EQ(yields_failed, 2);
}

TEST(Coroutine, NeverStartedBodyNeverRuns) {
  bool ran = false;
  {
    Coroutine<int> co([&](const Coroutine<int>::Yield&) -> Status {
      ran = true;
      return Status::Ok();
    });
  }
  EXPECT_FALSE(ran);
}

}  // namespace
}  // namespace vrg
