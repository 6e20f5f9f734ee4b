#pragma once
// The bus's samples as JSON for Foxglove (nlohmann-json), field for field as in idl/armtrack.idl;
// enums as their integer, times both as the exact integer ns (t_*_ns) and as {sec, nsec} ("stamp"),
// which Foxglove plots as a time. NaN and infinities become null. Each channel's JSON Schema is
// derived from an encoded sample, so that schema and messages cannot disagree.
#include <armtrack/dds/types.hpp>

#include <nlohmann/json.hpp>

#include <string>

namespace armtrack::bridge {

using Json = nlohmann::ordered_json;

Json to_json(const armtrack_msg_ImuSample& s);
Json to_json(const armtrack_msg_Detection& d);
Json to_json(const armtrack_msg_ArmState& a);
Json to_json(const armtrack_msg_NodeHealth& h);
Json to_json(const armtrack_msg_SessionInfo& s);

/// The message text (invalid UTF-8 in a bus string is replaced, never thrown on).
std::string encode(const Json& j);
/// JSON Schema (draft 2020-12) of messages shaped like `example`, titled `title`.
std::string json_schema(const Json& example, const std::string& title);

}  // namespace armtrack::bridge
