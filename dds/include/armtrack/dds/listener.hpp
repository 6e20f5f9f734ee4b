#pragma once
#include <armtrack/dds/entity.hpp>

#include <functional>

namespace armtrack::dds {

/// Owns a dds_listener_t whose callbacks are std::functions. Callbacks run on Cyclone's threads:
/// keep them short (set a flag, notify). The Listener must outlive the entity it is given to.
class Listener {
 public:
  std::function<void(dds_entity_t reader)> on_data_available;
  std::function<void(dds_entity_t reader, const dds_requested_deadline_missed_status_t&)>
      on_requested_deadline_missed;
  std::function<void(dds_entity_t reader, const dds_liveliness_changed_status_t&)> on_liveliness_changed;
  std::function<void(dds_entity_t reader, const dds_subscription_matched_status_t&)> on_subscription_matched;

  /// Every callback above installed (each does nothing while its std::function is empty).
  Listener();
  /// DATA_AVAILABLE only, delivered on the thread that received the data (Cyclone's receive thread
  /// for remote writers): no hand-over to another thread, which is what a waitset costs.
  explicit Listener(std::function<void(dds_entity_t reader)> data_available);
  ~Listener();
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;
  /// The C listener; hand it to Reader's constructor.
  const dds_listener_t* get() const noexcept { return listener_; }

 private:
  dds_listener_t* listener_;
};

}  // namespace armtrack::dds
