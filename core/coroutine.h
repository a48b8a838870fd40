// A procedure that hands values to its caller one at a time, as a coroutine does: the caller pulls
// with Next(), which runs the procedure until it yields the next value (or returns). Written
// procedurally ("descend, pinch, carry, release"), a script is read by a loop that owns what the
// script looks at.
//
// The procedure runs on a thread of its own, but the two sides take strict turns: while the body
// runs the caller waits in Next(), and while the caller runs the body waits in its yield. So the
// body may read what the caller owns between calls without locks, and the sequence of values is
// as deterministic as the body. C++17 has no stackful coroutines; a turn costs two thread
// handoffs (a few microseconds), small beside a cloth substep.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "core/status.h"

namespace vrg {

template <typename T>
class Coroutine {
 public:
  // Hands a value to the caller and waits for the next Next(). A non-ok Status means the caller
  // gave up (the Coroutine is being destroyed): the body must return at once, e.g. with it.
  using Yield = std::function<Status(T)>;
  using Body = std::function<Status(const Yield& yield)>;

  explicit Coroutine(Body body) : body_(std::move(body)) {}
  Coroutine(const Coroutine&) = delete;
  Coroutine& operator=(const Coroutine&) = delete;
  // A body still waiting in its yield gets a non-ok Status from it, and is joined.
  ~Coroutine() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mu_);
      cancelled_ = true;
      body_turn_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

  // Runs the body until its next value: the value; nullopt once the body returned ok (and on
  // every later call); the body's error if it failed (then nullopt on later calls).
  StatusOr<std::optional<T>> Next() {
    std::unique_lock<std::mutex> lock(mu_);
    if (done_) return Finished();
    if (!thread_.joinable()) {
      body_turn_ = true;
      thread_ = std::thread([this] { RunBody(); });
    } else {
      body_turn_ = true;
      cv_.notify_all();
    }
    cv_.wait(lock, [this] { return !body_turn_; });
    if (done_) return Finished();
    std::optional<T> value = std::move(value_);
    value_.reset();
    return value;
  }

 private:
  StatusOr<std::optional<T>> Finished() {
    Status st = std::exchange(status_, Status::Ok());
    if (!st.ok()) return st;
    return std::optional<T>();
  }

  static Status Cancelled() {
    return Status(StatusCode::kFailedPrecondition, "coroutine cancelled");
  }

  void RunBody() {
    const Yield yield = [this](T value) -> Status {
      std::unique_lock<std::mutex> lock(mu_);
      if (cancelled_) return Cancelled();
      value_ = std::move(value);
      body_turn_ = false;
      cv_.notify_all();
      cv_.wait(lock, [this] { return body_turn_; });
      return cancelled_ ? Cancelled() : Status::Ok();
    };
    {
      // Wait for the first Next() to let go of the lock: it set body_turn_ before starting us.
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this] { return body_turn_; });
    }
    Status st;
    try {
      st = body_(yield);
    } catch (const std::exception& e) {
      st = Status::Internal(std::string("coroutine body threw: ") + e.what());
    } catch (...) {
      st = Status::Internal("coroutine body threw");
    }
    std::lock_guard<std::mutex> lock(mu_);
    done_ = true;
    status_ = std::move(st);
    body_turn_ = false;
    cv_.notify_all();
  }

  Body body_;
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool body_turn_ = false;  // whose turn it is; guarded by mu_
  bool cancelled_ = false;
  bool done_ = false;
  Status status_;
  std::optional<T> value_;
};

}  // namespace vrg
