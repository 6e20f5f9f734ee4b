#pragma once
// Typed Topic / Writer / Reader over the idlc-generated C types. All armtrack types are fixed size
// (bounded strings, arrays): samples are copied in and out of caller memory, never loaned.
#include <armtrack/dds/entity.hpp>
#include <armtrack/dds/types.hpp>

#include <string>
#include <vector>

namespace armtrack::dds {

template <class T>
class Topic : public Entity {
 public:
  Topic(const Participant& participant, const std::string& name, const Qos* qos = nullptr)
      : Entity(create(participant, name, qos)), name_(name) {}
  const std::string& name() const noexcept { return name_; }

 private:
  static dds_entity_t create(const Participant& p, const std::string& name, const Qos* qos) {
    return check(dds_create_topic(p.handle(), TypeTraits<T>::descriptor(), name.c_str(),
                                  qos ? qos->get() : nullptr, nullptr),
                 "dds_create_topic", name);
  }
  std::string name_;
};

template <class T>
class Writer : public Entity {
 public:
  Writer(const Publisher& publisher, const Topic<T>& topic, const Qos& qos)
      : Entity(check(dds_create_writer(publisher.handle(), topic.handle(), qos.get(), nullptr),
                     "dds_create_writer", topic.name())),
        topic_(topic.name()) {}
  /// Publishes with the current time as source timestamp, and sends it now (see flush()).
  void write(const T& sample) const {
    check(dds_write(handle_, &sample), "dds_write", topic_);
    flush();
  }
  /// Publishes with an explicit source timestamp (ns since the Unix epoch), and sends it now.
  void write(const T& sample, dds_time_t source_timestamp) const {
    check(dds_write_ts(handle_, &sample, source_timestamp), "dds_write_ts", topic_);
    flush();
  }
  /// Publishes like write() but returns Cyclone's code instead of throwing (DDS_RETCODE_TIMEOUT when
  /// a reliable writer's history stayed full for the QoS's max blocking time).
  dds_return_t try_write(const T& sample, dds_time_t source_timestamp) const {
    const dds_return_t rc = dds_write_ts(handle_, &sample, source_timestamp);
    if (rc >= 0) flush();
    return rc;
  }
  /// Sends what Cyclone has queued for this writer. Without it, Cyclone packs samples and sends them
  /// from another thread: a thread hand-over that costs ~100 us on a loaded 2-core machine (measured
  /// with bench/dds; ddsperf flushes after every write too).
  void flush() const { dds_write_flush(handle_); }
  /// Unregisters and disposes the instance of `key_sample` (readers see NOT_ALIVE_DISPOSED).
  void dispose(const T& key_sample) const {
    check(dds_writedispose(handle_, &key_sample), "dds_writedispose", topic_);
  }
  /// Unregisters the instance of `key_sample` without disposing it: its deadline stops, readers see
  /// no writer left for it (an ended session's stream).
  void unregister(const T& key_sample) const {
    check(dds_unregister_instance(handle_, &key_sample), "dds_unregister_instance", topic_);
  }
  dds_publication_matched_status_t publication_matched() const {
    dds_publication_matched_status_t s{};
    check(dds_get_publication_matched_status(handle_, &s), "dds_get_publication_matched_status", topic_);
    return s;
  }
  dds_offered_deadline_missed_status_t offered_deadline_missed() const {
    dds_offered_deadline_missed_status_t s{};
    check(dds_get_offered_deadline_missed_status(handle_, &s), "dds_get_offered_deadline_missed_status",
          topic_);
    return s;
  }
  /// Waits until `n` readers match or the timeout passes; true when matched.
  bool wait_for_readers(uint32_t n, dds_duration_t timeout) const;
  const std::string& topic_name() const noexcept { return topic_; }

 private:
  std::string topic_;
};

/// One taken sample: the data and Cyclone's sample info (valid_data false for instance-state
/// notifications such as "no writers left").
template <class T>
struct Sample {
  T data;
  dds_sample_info_t info;
};

template <class T>
class Reader : public Entity {
 public:
  Reader(const Subscriber& subscriber, const Topic<T>& topic, const Qos& qos,
         const dds_listener_t* listener = nullptr)
      : Entity(check(dds_create_reader(subscriber.handle(), topic.handle(), qos.get(), listener),
                     "dds_create_reader", topic.name())),
        topic_(topic.name()) {}

  /// Takes up to `max` samples, appending them to `out`; returns how many were taken.
  size_t take(std::vector<Sample<T>>& out, size_t max = 64) {
    if (buffer_.size() != max) {  // the pointers change only with the buffer, not per call
      buffer_.resize(max);
      infos_.resize(max);
      ptrs_.resize(max);
      for (size_t i = 0; i < max; ++i) ptrs_[i] = &buffer_[i];
    }
    const dds_return_t n = check(
        dds_take(handle_, ptrs_.data(), infos_.data(), max, static_cast<uint32_t>(max)), "dds_take", topic_);
    for (dds_return_t i = 0; i < n; ++i) out.push_back({buffer_[i], infos_[i]});
    return static_cast<size_t>(n);
  }

  /// Takes up to `max` samples on loan (Cyclone's memory: no copy, and types with sequences need no
  /// buffers of ours), calls fn(const T&, const dds_sample_info_t&) for each, then returns the loan.
  /// The sample is valid only during the call. Returns how many were taken.
  template <class Fn>
  size_t take_each(Fn&& fn, size_t max = 16) {
    std::vector<void*> ptrs(max, nullptr);
    std::vector<dds_sample_info_t> infos(max);
    const dds_return_t n = check(
        dds_take(handle_, ptrs.data(), infos.data(), max, static_cast<uint32_t>(max)), "dds_take", topic_);
    struct Loan {  // returned even when fn throws
      dds_entity_t reader;
      std::vector<void*>& ptrs;
      dds_return_t n;
      ~Loan() {
        if (n > 0) (void)dds_return_loan(reader, ptrs.data(), n);
      }
    } loan{handle_, ptrs, n};
    for (dds_return_t i = 0; i < n; ++i) fn(*static_cast<const T*>(ptrs[i]), infos[i]);
    return static_cast<size_t>(n);
  }

  dds_requested_deadline_missed_status_t requested_deadline_missed() const {
    dds_requested_deadline_missed_status_t s{};
    check(dds_get_requested_deadline_missed_status(handle_, &s), "dds_get_requested_deadline_missed_status",
          topic_);
    return s;
  }
  dds_liveliness_changed_status_t liveliness_changed() const {
    dds_liveliness_changed_status_t s{};
    check(dds_get_liveliness_changed_status(handle_, &s), "dds_get_liveliness_changed_status", topic_);
    return s;
  }
  dds_sample_lost_status_t sample_lost() const {
    dds_sample_lost_status_t s{};
    check(dds_get_sample_lost_status(handle_, &s), "dds_get_sample_lost_status", topic_);
    return s;
  }
  dds_sample_rejected_status_t sample_rejected() const {
    dds_sample_rejected_status_t s{};
    check(dds_get_sample_rejected_status(handle_, &s), "dds_get_sample_rejected_status", topic_);
    return s;
  }
  dds_subscription_matched_status_t subscription_matched() const {
    dds_subscription_matched_status_t s{};
    check(dds_get_subscription_matched_status(handle_, &s), "dds_get_subscription_matched_status", topic_);
    return s;
  }
  const std::string& topic_name() const noexcept { return topic_; }

 private:
  std::string topic_;
  std::vector<T> buffer_;
  std::vector<dds_sample_info_t> infos_;
  std::vector<void*> ptrs_;
};

/// Polls until the writer has matched `n` readers (discovery is asynchronous).
template <class T>
bool Writer<T>::wait_for_readers(uint32_t n, dds_duration_t timeout) const {
  const dds_time_t deadline = dds_time() + timeout;
  while (publication_matched().current_count < n) {
    if (dds_time() > deadline) return false;
    dds_sleepfor(DDS_MSECS(10));
  }
  return true;
}

}  // namespace armtrack::dds
