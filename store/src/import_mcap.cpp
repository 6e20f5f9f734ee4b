// An MCAP file (as export_mcap writes it) -> a new session of the store, in one transaction.
#include <armtrack/store/mcap.hpp>

#include "mcap_format.hpp"
#include "mcap_types.hpp"
#include "rows.hpp"
#include "schema.hpp"

namespace armtrack::store {
namespace {
using detail::CdrIn;
using detail::McapContent;

constexpr const char* kArmStatePrefix = "armtrack/arm_state/";

SessionStatus status_of(const std::string& s, bool closed) {
  if (s == "complete") return SessionStatus::kComplete;
  if (s == "interrupted") return SessionStatus::kInterrupted;
  if (s == "incomplete") return SessionStatus::kIncomplete;
  if (s == "open") return SessionStatus::kOpen;
  return closed ? SessionStatus::kComplete : SessionStatus::kInterrupted;  // another writer's file
}

/// The channels of one file by role, each checked to carry our CDR.
struct Channels {
  std::uint16_t info = 0, imu = 0, det = 0, health = 0;
  std::map<std::uint16_t, std::string> tracks;  // channel -> track name
};

Channels classify(const McapContent& c, const std::string& file) {
  Channels ch;
  for (const auto& [id, channel] : c.channels) {
    const auto& t = channel.topic;
    std::uint16_t* role = t == "armtrack/session_info"  ? &ch.info
                          : t == "armtrack/imu"         ? &ch.imu
                          : t == "armtrack/detection"   ? &ch.det
                          : t == "armtrack/node_health" ? &ch.health
                                                        : nullptr;
    const bool track = t.rfind(kArmStatePrefix, 0) == 0;
    if (!role && !track) continue;  // joint angles (ArmState's), or another program's channel
    if (channel.encoding != "cdr")
      throw StoreError(file + ": channel " + t +
                       ": expected message encoding 'cdr' (an armtrack export), found '" + channel.encoding +
                       "'");
    if (role)
      *role = id;
    else
      ch.tracks[id] = t.substr(std::string(kArmStatePrefix).size());
  }
  if (!ch.info) throw StoreError(file + ": no armtrack/session_info channel: not an armtrack session export");
  return ch;
}

/// The session as its SessionInfo messages and the armtrack.session metadata describe it.
SessionRow session_of(const McapContent& c, const Channels& ch, const std::string& file) {
  SessionRow row;
  bool seen = false, closed = false;
  for (std::size_t i = 0; i < c.messages.size(); ++i) {
    const auto& m = c.messages[i];
    if (m.channel != ch.info) continue;
    CdrIn in(m.data, file + ": message " + std::to_string(i) + " (armtrack/session_info)");
    SessionMeta meta;
    std::int32_t state = 0;
    detail::visit_session(in, meta, state);
    if (!seen || state == 1) row.meta = meta;  // the CLOSED one carries the end time
    closed = closed || state == 1;
    seen = true;
  }
  if (!seen) throw StoreError(file + ": no SessionInfo message: not an armtrack session export");
  const auto it = c.metadata.find("armtrack.session");
  const std::map<std::string, std::string> none;
  const auto& extra = it == c.metadata.end() ? none : it->second;
  auto get = [&](const char* k) {
    const auto e = extra.find(k);
    return e == extra.end() ? std::string() : e->second;
  };
  row.status = status_of(get("status"), closed);
  row.recorder_version = get("recorder_version");
  const auto last = get("t_last_sample_ns");
  row.t_last_sample_ns = last.empty() ? 0 : std::int64_t{std::stoll(last)};
  return row;
}

template <class R>
R decode(const McapContent::Message& m, const detail::McapContext& ctx, const std::string& what) {
  R r;
  CdrIn in(m.data, what);
  detail::fields(in, r, ctx);
  return r;
}

std::string track_meta(const McapContent& c, std::uint16_t channel, const char* key) {
  const auto& md = c.channels.at(channel).metadata;
  const auto it = md.find(key);
  return it == md.end() ? std::string() : it->second;
}

}  // namespace

McapImport import_mcap(Database& db, const std::filesystem::path& file) {
  const std::string name = file.string();
  const auto c = detail::read_mcap(file);
  const auto ch = classify(c, name);
  McapImport out;
  out.session = session_of(c, ch, name);
  const auto& meta = out.session.meta;
  for (const auto& s : db.list_sessions())
    if (s.meta.patient_id == meta.patient_id && s.meta.session_id == meta.session_id)
      throw StoreError(name + ": patient " + meta.patient_id + "'s session " + meta.session_id +
                       " is already in " + db.path().string() + " as session " + std::to_string(s.key) +
                       " (delete it first to import it again)");
  sqlite3* h = db.handle();
  detail::Transaction tx(h);
  out.key = detail::query_int(h, "SELECT coalesce(max(id), 0) + 1 FROM sessions");
  detail::upsert_session(h, out.key, meta);
  detail::Statement upd(h,
                        "UPDATE sessions SET status = ?, recorder_version = ?, t_end_ns = ?, "
                        "t_last_sample_ns = ? WHERE id = ?");
  upd.bind(1, std::string(to_string(out.session.status)))
      .bind(2, out.session.recorder_version)
      .bind(3, meta.t_end_ns)
      .bind(4, out.session.t_last_sample_ns)
      .bind(5, out.key);
  upd.run();
  std::map<std::uint16_t, std::int64_t> track_id;
  for (const auto& [channel, track] : ch.tracks) {
    detail::Statement t(
        h, "INSERT INTO arm_tracks (session, name, method, settings, created_ns) VALUES (?,?,?,?,?)");
    const auto created = track_meta(c, channel, "created_ns");
    t.bind(1, out.key)
        .bind(2, track)
        .bind(3, track_meta(c, channel, "method"))
        .bind(4, track_meta(c, channel, "settings"))
        .bind(5, created.empty() ? meta.t_start_ns : std::int64_t{std::stoll(created)});
    t.run();
    track_id[channel] = sqlite3_last_insert_rowid(h);
  }
  detail::Statement imu(h, detail::kInsertImu), det(h, detail::kInsertDetection),
      arm(h, detail::kInsertArmState), health(h, detail::kInsertHealth);
  const detail::McapContext ctx{meta.patient_id, meta.session_id, detail::IdlTrack::kCausal};
  for (std::size_t i = 0; i < c.messages.size(); ++i) {
    const auto& m = c.messages[i];
    const auto what = name + ": message " + std::to_string(i) + " (" + c.channels.at(m.channel).topic + ")";
    const auto recv = static_cast<std::int64_t>(m.publish_time);
    if (m.channel == ch.imu) {
      auto r = decode<ImuRecord>(m, ctx, what);
      r.t_recv_ns = recv;
      detail::insert(imu, out.key, r);
      ++out.imu;
    } else if (m.channel == ch.det) {
      auto r = decode<DetectionRecord>(m, ctx, what);
      r.t_recv_ns = recv;
      detail::insert(det, out.key, r);
      ++out.detections;
    } else if (m.channel == ch.health) {
      auto r = decode<HealthRecord>(m, ctx, what);
      r.t_recv_ns = recv;
      detail::insert(health, out.key, r);
      ++out.health;
    } else if (const auto t = track_id.find(m.channel); t != track_id.end()) {
      auto r = decode<ArmStateRecord>(m, ctx, what);
      r.t_recv_ns = recv;
      detail::insert(arm, t->second, r);
      ++out.states;
    }
  }
  tx.commit();
  out.tracks = track_id.size();
  if (auto s = db.session(out.key)) out.session = *s;
  return out;
}

}  // namespace armtrack::store
