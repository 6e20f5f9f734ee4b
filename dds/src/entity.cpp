#include <armtrack/dds/entity.hpp>
#include <armtrack/dds/listener.hpp>
#include <armtrack/dds/waitset.hpp>

#include <string>
#include <utility>

namespace armtrack::dds {

namespace {
std::string message(const char* call, dds_return_t rc, const std::string& context) {
  std::string m = std::string(call) + ": " + dds_strretcode(rc);
  if (!context.empty()) m += " (" + context + ")";
  return m;
}
}  // namespace

Error::Error(const char* call, dds_return_t rc, const std::string& context)
    : std::runtime_error(message(call, rc, context)), code_(rc) {}

dds_return_t check(dds_return_t rc, const char* call, const std::string& context) {
  if (rc < 0) throw Error(call, rc, context);
  return rc;
}

void Entity::reset() noexcept {
  if (handle_ > 0) (void)dds_delete(handle_);
  handle_ = 0;
}

void Entity::set_status_mask(uint32_t mask) const {
  check(dds_set_status_mask(handle_, mask), "dds_set_status_mask");
}

void Entity::set_listener(const dds_listener_t* listener) const {
  check(dds_set_listener(handle_, listener), "dds_set_listener");
}

Domain::Domain(dds_domainid_t id, const std::string& config_xml)
    : Entity(check(dds_create_domain(id, config_xml.c_str()), "dds_create_domain",
                   "domain " + std::to_string(id))),
      id_(id) {}

Participant::Participant(dds_domainid_t domain, const Qos* qos)
    : Entity(check(dds_create_participant(domain, qos ? qos->get() : nullptr, nullptr),
                   "dds_create_participant")) {}

Publisher::Publisher(const Participant& participant, const Qos& qos)
    : Entity(check(dds_create_publisher(participant.handle(), qos.get(), nullptr), "dds_create_publisher")) {}

Subscriber::Subscriber(const Participant& participant, const Qos& qos)
    : Entity(
          check(dds_create_subscriber(participant.handle(), qos.get(), nullptr), "dds_create_subscriber")) {}

GuardCondition::GuardCondition(const Participant& participant)
    : Entity(check(dds_create_guardcondition(participant.handle()), "dds_create_guardcondition")) {}

void GuardCondition::set(bool triggered) const {
  check(dds_set_guardcondition(handle_, triggered), "dds_set_guardcondition");
}

ReadCondition::ReadCondition(const Entity& reader, uint32_t mask)
    : Entity(check(dds_create_readcondition(reader.handle(), mask), "dds_create_readcondition")) {}

WaitSet::WaitSet(const Participant& participant)
    : Entity(check(dds_create_waitset(participant.handle()), "dds_create_waitset")) {}

void WaitSet::attach(const Entity& condition_or_entity, dds_attach_t token) const {
  check(dds_waitset_attach(handle_, condition_or_entity.handle(), token), "dds_waitset_attach");
}

void WaitSet::attach_status(const Entity& entity, uint32_t status_mask, dds_attach_t token) const {
  entity.set_status_mask(status_mask);
  check(dds_waitset_attach(handle_, entity.handle(), token), "dds_waitset_attach");
}

void WaitSet::detach(const Entity& condition_or_entity) const {
  check(dds_waitset_detach(handle_, condition_or_entity.handle()), "dds_waitset_detach");
}

std::vector<dds_attach_t> WaitSet::wait(std::chrono::nanoseconds timeout) const {
  dds_attach_t triggered[32];
  const dds_return_t n = check(dds_waitset_wait(handle_, triggered, 32, timeout.count()), "dds_waitset_wait");
  return std::vector<dds_attach_t>(triggered, triggered + (n < 32 ? n : 32));
}

namespace {
Listener* self(void* arg) { return static_cast<Listener*>(arg); }
}  // namespace

Listener::Listener() : listener_(dds_create_listener(this)) {
  dds_lset_data_available(listener_, [](dds_entity_t r, void* arg) {
    if (self(arg)->on_data_available) self(arg)->on_data_available(r);
  });
  dds_lset_requested_deadline_missed(
      listener_, [](dds_entity_t r, const dds_requested_deadline_missed_status_t s, void* arg) {
        if (self(arg)->on_requested_deadline_missed) self(arg)->on_requested_deadline_missed(r, s);
      });
  dds_lset_liveliness_changed(listener_,
                              [](dds_entity_t r, const dds_liveliness_changed_status_t s, void* arg) {
                                if (self(arg)->on_liveliness_changed) self(arg)->on_liveliness_changed(r, s);
                              });
  dds_lset_subscription_matched(listener_,
                                [](dds_entity_t r, const dds_subscription_matched_status_t s, void* arg) {
                                  if (self(arg)->on_subscription_matched)
                                    self(arg)->on_subscription_matched(r, s);
                                });
}

Listener::Listener(std::function<void(dds_entity_t reader)> data_available)
    : on_data_available(std::move(data_available)), listener_(dds_create_listener(this)) {
  // Only DATA_AVAILABLE: the other statuses stay with their status conditions and get_*_status.
  dds_lset_data_available(listener_, [](dds_entity_t r, void* arg) {
    if (self(arg)->on_data_available) self(arg)->on_data_available(r);
  });
}

Listener::~Listener() { dds_delete_listener(listener_); }

}  // namespace armtrack::dds
