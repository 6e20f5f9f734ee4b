// A stored session -> an MCAP file (layout in mcap.hpp; the container in mcap_writer.cpp).
#include <armtrack/store/mcap.hpp>
#include <armtrack/version.hpp>

#include <algorithm>

#include "mcap_format.hpp"
#include "mcap_types.hpp"

namespace armtrack::store {
namespace detail {
// The text of idl/armtrack.idl, generated into the build tree by store/CMakeLists.txt.
extern const char* const kArmtrackIdl;
}  // namespace detail

namespace {
using detail::CdrOut;
using detail::IdlTrack;
using detail::McapContext;

IdlTrack idl_track(const TrackRow& t) {
  if (t.name == "lagged") return IdlTrack::kLagged;
  if (t.method.find("smooth") != std::string::npos || t.name == "smoothed") return IdlTrack::kSmoothed;
  return IdlTrack::kCausal;
}

std::uint64_t u(std::int64_t ns) { return ns > 0 ? static_cast<std::uint64_t>(ns) : 0; }

/// One message to write: its log time, which stream, the row.
struct Item {
  std::int64_t t;
  int stream;  // 0 session info, 1 imu, 2 detection, 3 health, 4 + 2k arm state of track k, 5 + 2k angles
  std::size_t row;
};

std::vector<Item> in_time_order(const SessionData& d) {
  std::vector<Item> items;
  items.reserve(d.imu.size() + d.detections.size() + d.health.size() + 2);
  items.push_back({d.session.meta.t_start_ns, 0, 0});
  if (d.session.meta.t_end_ns > 0) items.push_back({d.session.meta.t_end_ns, 0, 1});
  for (std::size_t i = 0; i < d.imu.size(); ++i) items.push_back({d.imu[i].t_meas_ns, 1, i});
  for (std::size_t i = 0; i < d.detections.size(); ++i)
    items.push_back({d.detections[i].t_exposure_ns, 2, i});
  for (std::size_t i = 0; i < d.health.size(); ++i) items.push_back({d.health[i].t_ns, 3, i});
  for (std::size_t k = 0; k < d.tracks.size(); ++k)
    for (std::size_t i = 0; i < d.tracks[k].states.size(); ++i) {
      const int s = 4 + 2 * static_cast<int>(k);
      items.push_back({d.tracks[k].states[i].t_meas_ns, s, i});
      items.push_back({d.tracks[k].states[i].t_meas_ns, s + 1, i});
    }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.t < b.t; });
  return items;
}

}  // namespace

void export_mcap(const SessionData& data, const std::filesystem::path& file) { export_mcap(data, file, {}); }

void export_mcap(const SessionData& loaded, const std::filesystem::path& file, const McapOptions& options) {
  // Loaded without every_stream: the one track it holds.
  SessionData one;
  if (loaded.tracks.empty() && !loaded.track.empty()) {
    one = loaded;
    TrackRow t;
    t.name = loaded.track;
    one.tracks.push_back({t, loaded.states});
  }
  const SessionData& d = one.tracks.empty() ? loaded : one;
  const auto& meta = d.session.meta;
  detail::McapWriterOptions o;
  o.chunk_size = options.chunk_size;
  o.zstd_level = options.zstd_level;
  o.library = std::string("armtrack ") + kVersion;
  detail::McapWriter w(file, o);
  auto schema = [&](const char* type) {
    return w.add_schema(std::string("armtrack::msg::") + type, "omgidl", detail::kArmtrackIdl);
  };
  const auto s_info = schema("SessionInfo"), s_imu = schema("ImuSample"), s_det = schema("Detection"),
             s_arm = schema("ArmState"), s_angles = schema("JointAngles"), s_health = schema("NodeHealth");
  std::vector<std::uint16_t> channel(4 + 2 * d.tracks.size());
  channel[0] = w.add_channel(s_info, "armtrack/session_info", "cdr", {});
  channel[1] = w.add_channel(s_imu, "armtrack/imu", "cdr", {});
  channel[2] = w.add_channel(s_det, "armtrack/detection", "cdr", {});
  channel[3] = w.add_channel(s_health, "armtrack/node_health", "cdr", {});
  std::vector<McapContext> track_ctx;
  for (std::size_t k = 0; k < d.tracks.size(); ++k) {
    const auto& t = d.tracks[k].row;
    channel[4 + 2 * k] = w.add_channel(s_arm, "armtrack/arm_state/" + t.name, "cdr",
                                       {{"track", t.name},
                                        {"method", t.method},
                                        {"settings", t.settings},
                                        {"created_ns", std::to_string(t.created_ns)}});
    channel[5 + 2 * k] =
        w.add_channel(s_angles, "armtrack/joint_angles/" + t.name, "cdr", {{"track", t.name}});
    track_ctx.push_back({meta.patient_id, meta.session_id, idl_track(t)});
  }
  w.add_metadata("armtrack.session", {{"patient_id", meta.patient_id},
                                      {"session_id", meta.session_id},
                                      {"status", to_string(d.session.status)},
                                      {"recorder_version", d.session.recorder_version},
                                      {"t_last_sample_ns", std::to_string(d.session.t_last_sample_ns)},
                                      {"exported_by", std::string("armtrack ") + kVersion}});

  const McapContext ctx{meta.patient_id, meta.session_id, IdlTrack::kCausal};
  CdrOut out;
  for (const auto& it : in_time_order(d)) {
    out.clear();
    const auto ch = channel[static_cast<std::size_t>(it.stream)];
    if (it.stream == 0) {
      std::int32_t state = static_cast<std::int32_t>(it.row);  // 0 OPEN (start), 1 CLOSED (end)
      SessionMeta m = meta;
      if (state == 0) m.t_end_ns = 0;
      detail::visit_session(out, m, state);
      w.write(ch, 0, u(it.t), u(it.t), out.bytes());
    } else if (it.stream == 1) {
      const auto& r = d.imu[it.row];
      detail::fields(out, r, ctx);
      w.write(ch, static_cast<std::uint32_t>(r.sequence_number), u(it.t), u(r.t_recv_ns), out.bytes());
    } else if (it.stream == 2) {
      const auto& r = d.detections[it.row];
      detail::fields(out, r, ctx);
      w.write(ch, static_cast<std::uint32_t>(r.frame_number), u(it.t), u(r.t_recv_ns), out.bytes());
    } else if (it.stream == 3) {
      const auto& r = d.health[it.row];
      detail::fields(out, r, ctx);
      w.write(ch, 0, u(it.t), u(r.t_recv_ns), out.bytes());
    } else {
      const auto k = static_cast<std::size_t>((it.stream - 4) / 2);
      const auto& r = d.tracks[k].states[it.row];
      const bool angles = (it.stream - 4) % 2 == 1;  // derived here: published = measured
      if (angles)
        detail::write_joint_angles(out, r, track_ctx[k]);
      else
        detail::fields(out, r, track_ctx[k]);
      w.write(ch, static_cast<std::uint32_t>(r.sequence_number), u(it.t), u(angles ? it.t : r.t_recv_ns),
              out.bytes());
    }
  }
  w.finish();
}

}  // namespace armtrack::store
