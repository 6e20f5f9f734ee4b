#pragma once
// Creating the typed topic of a stream with its profile's topic QoS, so that every node uses the
// same name and QoS for it.
#include <armtrack/dds/topic.hpp>
#include <armtrack/qos/profiles.hpp>

namespace armtrack::qos {

/// The stream each generated type travels on.
template <class T>
constexpr Stream stream_of();
template <>
constexpr Stream stream_of<armtrack_msg_ImuSample>() {
  return Stream::kImu;
}
template <>
constexpr Stream stream_of<armtrack_msg_Detection>() {
  return Stream::kDetection;
}
template <>
constexpr Stream stream_of<armtrack_msg_ArmState>() {
  return Stream::kArmState;
}
template <>
constexpr Stream stream_of<armtrack_msg_SessionInfo>() {
  return Stream::kSessionInfo;
}
template <>
constexpr Stream stream_of<armtrack_msg_NodeHealth>() {
  return Stream::kNodeHealth;
}

/// The topic of T's stream, with the profile's name and topic QoS.
template <class T>
dds::Topic<T> make_topic(const dds::Participant& participant) {
  const auto q = topic_qos(stream_of<T>());
  return dds::Topic<T>(participant, profile(stream_of<T>()).topic, &q);
}

/// The topic of a stream that shares T's type (kArmStateLagged for ArmState), its name and topic QoS.
template <class T>
dds::Topic<T> make_topic(const dds::Participant& participant, Stream stream) {
  const auto q = topic_qos(stream);
  return dds::Topic<T>(participant, profile(stream).topic, &q);
}

/// A writer of T's stream with the profile's writer QoS.
template <class T>
dds::Writer<T> make_writer(const dds::Publisher& publisher, const dds::Topic<T>& topic) {
  return dds::Writer<T>(publisher, topic, writer_qos(stream_of<T>()));
}

/// A writer with the writer QoS of `stream` (a stream that shares T's type).
template <class T>
dds::Writer<T> make_writer(const dds::Publisher& publisher, const dds::Topic<T>& topic, Stream stream) {
  return dds::Writer<T>(publisher, topic, writer_qos(stream));
}

/// A reader of T's stream with the profile's reader QoS.
template <class T>
dds::Reader<T> make_reader(const dds::Subscriber& subscriber, const dds::Topic<T>& topic,
                           const dds_listener_t* listener = nullptr) {
  return dds::Reader<T>(subscriber, topic, reader_qos(stream_of<T>()), listener);
}

/// A reader with the reader QoS of `stream` (a stream that shares T's type).
template <class T>
dds::Reader<T> make_reader(const dds::Subscriber& subscriber, const dds::Topic<T>& topic, Stream stream,
                           const dds_listener_t* listener = nullptr) {
  return dds::Reader<T>(subscriber, topic, reader_qos(stream), listener);
}

}  // namespace armtrack::qos
