#pragma once
// A bounded hand-over between a thread that must never wait (a DDS reader on the home's bus) and one
// that may (a writer on the WAN): when full, the oldest item goes (and is counted), the producer never
// blocks. Live samples are worth little once stale; every one of them is in the store anyway.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

namespace armtrack::link {

template <class T>
class DropOldestQueue {
 public:
  explicit DropOldestQueue(std::size_t capacity) : capacity_(capacity) {}
  void push(T item) {
    {
      std::lock_guard lk(m_);
      if (q_.size() >= capacity_) {
        q_.pop_front();
        ++dropped_;
      }
      q_.push_back(std::move(item));
    }
    cv_.notify_one();
  }
  /// The oldest item, waiting up to `timeout`; nullopt when none came.
  std::optional<T> pop(std::chrono::milliseconds timeout) {
    std::unique_lock lk(m_);
    if (!cv_.wait_for(lk, timeout, [&] { return !q_.empty(); })) return std::nullopt;
    T item = std::move(q_.front());
    q_.pop_front();
    return item;
  }
  std::uint64_t dropped() const {
    std::lock_guard lk(m_);
    return dropped_;
  }
  std::size_t size() const {
    std::lock_guard lk(m_);
    return q_.size();
  }

 private:
  std::size_t capacity_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::deque<T> q_;
  std::uint64_t dropped_ = 0;
};

}  // namespace armtrack::link
