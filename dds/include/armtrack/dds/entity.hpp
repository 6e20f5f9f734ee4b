#pragma once
// Move-only RAII owners over the Cyclone DDS C API. One owner per handle: the destructor deletes the
// entity (and with it its children) and never throws. Create the Participant first so that it is
// destroyed last. Every dds_return_t goes through check(), which names the failing call.
#include <dds/dds.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace armtrack::dds {

/// A failed Cyclone call. what() reads "dds_create_writer: DDS_RETCODE_BAD_PARAMETER (...)".
class Error : public std::runtime_error {
 public:
  Error(const char* call, dds_return_t rc, const std::string& context = {});
  dds_return_t code() const noexcept { return code_; }

 private:
  dds_return_t code_;
};

/// Returns rc when it is not an error (>= 0); throws Error naming `call` otherwise.
dds_return_t check(dds_return_t rc, const char* call, const std::string& context = {});

/// Owns one entity handle. Moving transfers ownership; the moved-from object owns nothing.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) noexcept : handle_(handle) {}
  ~Entity() { reset(); }
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  dds_entity_t handle() const noexcept { return handle_; }
  explicit operator bool() const noexcept { return handle_ > 0; }
  /// Deletes the entity now (children included). Errors are ignored: a destructor must not throw.
  void reset() noexcept;
  /// Enables the given DDS_*_STATUS bits for status conditions/listeners.
  void set_status_mask(uint32_t mask) const;
  /// Installs `listener` (nullptr removes it). Waits for callbacks in progress on this entity to end,
  /// so after set_listener(nullptr) none runs: never call it from the entity's own callback.
  void set_listener(const dds_listener_t* listener) const;

 protected:
  dds_entity_t handle_ = 0;
};

/// Owns a dds_qos_t. Filled by qos/ only.
class Qos {
 public:
  Qos() : qos_(dds_create_qos()) {}
  ~Qos() {
    if (qos_ != nullptr) dds_delete_qos(qos_);
  }
  Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}
  Qos& operator=(Qos&& other) noexcept {
    if (this != &other) {
      if (qos_ != nullptr) dds_delete_qos(qos_);
      qos_ = std::exchange(other.qos_, nullptr);
    }
    return *this;
  }
  Qos(const Qos& other) : qos_(dds_create_qos()) { (void)dds_copy_qos(qos_, other.qos_); }
  Qos& operator=(const Qos& other) {
    if (this != &other) (void)dds_copy_qos(qos_, other.qos_);
    return *this;
  }
  dds_qos_t* get() const noexcept { return qos_; }

 private:
  dds_qos_t* qos_;
};

/// A domain created with its own configuration (Cyclone XML), beside the one CYCLONEDDS_URI gives:
/// e.g. the home-to-hospital link's TCP + DDS Security domain in the same process as the local bus.
/// Deleting it deletes every entity in it. Throws Error when Cyclone refuses the configuration.
class Domain : public Entity {
 public:
  Domain(dds_domainid_t id, const std::string& config_xml);
  dds_domainid_t id() const noexcept { return id_; }

 private:
  dds_domainid_t id_;
};

/// The domain participant. Domain DDS_DOMAIN_DEFAULT takes CYCLONEDDS_URI's domain.
class Participant : public Entity {
 public:
  explicit Participant(dds_domainid_t domain = DDS_DOMAIN_DEFAULT, const Qos* qos = nullptr);
};

/// A publisher; its QoS carries the partition (see qos::partition()).
class Publisher : public Entity {
 public:
  Publisher(const Participant& participant, const Qos& qos);
};

/// A subscriber; its QoS carries the partition (see qos::partition()).
class Subscriber : public Entity {
 public:
  Subscriber(const Participant& participant, const Qos& qos);
};

/// A guard condition, triggered by hand (e.g. from a signal handler's thread) to wake a WaitSet.
class GuardCondition : public Entity {
 public:
  explicit GuardCondition(const Participant& participant);
  void set(bool triggered) const;
};

/// A read condition on a reader: triggers while samples in the given states are present.
class ReadCondition : public Entity {
 public:
  explicit ReadCondition(const Entity& reader, uint32_t mask = DDS_ANY_STATE);
};

}  // namespace armtrack::dds
