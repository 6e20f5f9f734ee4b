#include <armtrack/link/compress.hpp>
#include <armtrack/link/forwarder.hpp>

#include <algorithm>
#include <chrono>

namespace armtrack::link {

namespace {

bool same_totals(const store::Manifest& a, const store::Manifest& b) {
  if (a.status != b.status || a.final != b.final || a.session_row != b.session_row ||
      a.track_rows != b.track_rows || a.streams.size() != b.streams.size())
    return false;
  for (std::size_t i = 0; i < a.streams.size(); ++i) {
    const auto &x = a.streams[i], &y = b.streams[i];
    if (x.stream != y.stream || x.rows != y.rows || x.last != y.last || x.checksum != y.checksum)
      return false;
  }
  return true;
}

}  // namespace

// Batch ids count on from the wall clock's nanoseconds, not from 1: the hospital's receipts name a
// batch by its id, and a receipt still on its way for the batch of an earlier forwarder of this home
// (a link restarted, a store opened again) must not pass for one of this forwarder's batches (seen:
// a batch whose write had failed taken as received, its stream then waiting for it for ever).
Forwarder::Forwarder(const std::filesystem::path& db, std::string patient, ForwarderOptions o)
    : source_(db),
      patient_(std::move(patient)),
      o_(o),
      window_(o.flow),
      next_batch_id_(static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                    std::chrono::system_clock::now().time_since_epoch())
                                                    .count())) {}

Forwarder::Session* Forwarder::by_id(const std::string& session_id) {
  for (auto& [key, s] : sessions_)
    if (s.id == session_id) return &s;
  return nullptr;
}

void Forwarder::on_hello(std::uint64_t epoch, std::uint64_t limit_bytes_s, Clock::time_point now) {
  const double rate = 0.9 * static_cast<double>(limit_bytes_s);
  if (rate != pace_rate_) {
    pace_rate_ = rate;
    pace_tokens_ = 0;
    pace_last_ = now;
  }
  const bool fresh = !epoch_ || *epoch_ != epoch || !online_;
  epoch_ = epoch;
  online_ = true;
  if (!fresh) return;
  // Everything the hospital says from now on is about its disk as this epoch found it: ask again.
  in_flight_.clear();
  window_.reset();
  for (auto& [key, s] : sessions_) {
    s.changed = true;
    for (auto& [name, st] : s.streams) {
      st.marked = false;
      st.sent = st.committed;
    }
  }
}

void Forwarder::on_offline() {
  online_ = false;
  in_flight_.clear();
  window_.reset();
}

// True while the batches sent are ahead of the pace (refills the bucket first; up to a second of
// rate may be saved up, as the hospital allows two).
bool Forwarder::paced_out(Clock::time_point now) {
  if (pace_rate_ <= 0) return false;
  const double dt = std::chrono::duration<double>(now - pace_last_).count();
  pace_last_ = now;
  pace_tokens_ = std::min(pace_rate_, pace_tokens_ + pace_rate_ * std::max(dt, 0.0));
  return pace_tokens_ <= 0;
}

void Forwarder::go_back() {
  ++stats_.go_backs;
  in_flight_.clear();
  window_.reset();
  for (auto& [key, s] : sessions_)
    for (auto& [name, st] : s.streams) st.sent = st.committed;
}

void Forwarder::on_ack(const armtrack_msg_LinkAck& ack, Clock::time_point now) {
  if (ack.state == armtrack_msg_LINK_ACK_HELLO) return on_hello(ack.epoch, ack.rows, now);
  if (!epoch_ || ack.epoch != *epoch_) return;  // from before the hospital restarted
  if (ack.state == armtrack_msg_LINK_ACK_RECEIVED) {
    for (auto& f : in_flight_)
      if (f.batch_id == ack.batch_id && !f.received) {
        f.received = true;
        window_.on_received(f.bytes, now - f.sent, now);
      }
    while (!in_flight_.empty() && in_flight_.front().received) in_flight_.pop_front();
    return;
  }
  Session* s = by_id(ack.session_id);
  if (s == nullptr) return;
  if (ack.state == armtrack_msg_LINK_ACK_COMPLETE) {
    source_.confirm(s->key, s->manifest);
    ++stats_.sessions_completed;
    sessions_.erase(s->key);
    return;
  }
  Stream& st = s->streams[ack.stream];
  if (ack.state == armtrack_msg_LINK_ACK_RESEND) {
    ++stats_.resends;
    st.committed = st.sent = st.rows_here = 0;
    st.marked = true;
    return;
  }
  if (ack.state == armtrack_msg_LINK_ACK_COMMITTED) {
    // Commits of one stream arrive in order; an older one (before a go-back) never lowers the mark.
    st.committed = std::max<std::int64_t>(st.committed, ack.committed);
    if (!st.marked) st.committed = ack.committed;  // the first word of this epoch is the truth
    st.rows_here = static_cast<std::int64_t>(ack.rows);
    st.marked = true;
    st.sent = std::max(st.sent, st.committed);
  }
}

void Forwarder::refresh(Session& s) {
  // An ended session's manifest carries checksums: built once (it reads every row), then kept.
  store::Manifest m = source_.manifest(s.key, false);
  if (m.status != store::SessionStatus::kOpen) {
    if (s.final_sent && s.manifest.streams.size() == m.streams.size()) return;
    m = source_.manifest(s.key, true);
    s.final_sent = true;
  }
  s.open = m.status == store::SessionStatus::kOpen;
  s.id = m.session_id;
  for (const auto& d : m.streams) {
    Stream& st = s.streams[d.stream];
    st.home_rows = d.rows;
    st.home_last = d.last;
  }
  if (!same_totals(m, s.manifest)) s.changed = true;
  s.manifest = std::move(m);
}

void Forwarder::scan(Clock::time_point now) {
  last_scan_ = now;
  for (const store::SessionKey key : source_.unconfirmed()) {
    auto [it, fresh] = sessions_.try_emplace(key);
    if (fresh) it->second.key = key;
  }
  for (auto& [key, s] : sessions_) refresh(s);
}

void Forwarder::send_manifest(Session& s, Clock::time_point now, std::vector<Outgoing>& out) {
  Outgoing m;
  m.kind = armtrack_msg_LINK_MANIFEST;
  m.session_id = s.id;
  m.batch_id = next_batch_id_++;
  const auto raw = store::encode(s.manifest);
  m.raw_size = static_cast<std::uint32_t>(raw.size());
  m.payload = compress(raw, o_.zstd_level);
  spend(m.payload.size());
  ++stats_.manifests;
  stats_.payload_bytes += m.payload.size();
  stats_.raw_bytes += raw.size();
  s.changed = false;
  s.last_manifest = now;
  out.push_back(std::move(m));
}

bool Forwarder::send_batch(Session& s, const std::string& name, Stream& st, Clock::time_point now,
                           std::vector<Outgoing>& out) {
  if (!st.marked || !window_.can_send(o_.batch_bytes / 2) || paced_out(now)) return false;
  // A running session's rows go out as the recorder commits them, each stream once a trickle period,
  // the streams spread evenly over the period (all of a second's rows in one burst would hold the live
  // stream behind them in the uplink's queue); a stream with more than a batch waiting (after an
  // outage) sends its next one at once, as the window allows. An ended session's rows go up to its
  // last cursor as fast as the window allows.
  const bool trickle = s.open;
  const bool more_waiting = st.last_read == Clock::time_point{};  // or never read yet
  if (trickle && !more_waiting && (now - st.last_read < o_.trickle_period || now < s.next_trickle))
    return false;
  if (!trickle && st.sent >= st.home_last) return false;
  store::RowBatch b =
      source_.read(s.key, name, st.sent, trickle ? INT64_MAX : st.home_last, o_.batch_rows, o_.batch_bytes);
  if (trickle) {
    st.last_read =
        b.rows > 0 && b.bytes.size() >= o_.batch_bytes / 2 ? Clock::time_point{} : now;  // more waiting?
    if (b.rows == 0) return false;
    st.home_last = std::max(st.home_last, b.last);
    s.next_trickle = now + o_.trickle_period / static_cast<long>(std::max<std::size_t>(1, s.streams.size()));
  }
  Outgoing o;
  o.session_id = s.id;
  o.stream = name;
  o.after = st.sent;
  o.batch_id = next_batch_id_++;
  if (b.rows == 0) {
    // Nothing left up to the home's last cursor (rows removed meanwhile): an empty batch moves the
    // hospital's mark there; the final checksums decide whether that was right.
    o.last = st.home_last;
    o.codec = armtrack_msg_LINK_CODEC_RAW;
  } else {
    o.last = b.last;
    o.rows = b.rows;
    o.raw_size = static_cast<std::uint32_t>(b.bytes.size());
    o.payload = compress(b.bytes, o_.zstd_level);
  }
  st.sent = o.last;
  spend(o.payload.size());
  const std::size_t wire = o.payload.size() + 64;
  window_.on_sent(wire);
  in_flight_.push_back({o.batch_id, wire, now, false});
  ++stats_.batches;
  stats_.rows_sent += o.rows;
  stats_.payload_bytes += o.payload.size();
  stats_.raw_bytes += o.raw_size;
  out.push_back(std::move(o));
  return true;
}

std::vector<Outgoing> Forwarder::next(Clock::time_point now) {
  std::vector<Outgoing> out;
  if (!online_) return out;
  if (last_scan_ == Clock::time_point{} || now - last_scan_ >= o_.scan_period) scan(now);
  for (const auto& f : in_flight_)
    if (!f.received) {
      if (now - f.sent > o_.retransmit_after) go_back();
      break;
    }
  for (auto& [key, s] : sessions_)
    if (!s.id.empty() && (s.changed || now - s.last_manifest >= o_.manifest_period))
      send_manifest(s, now, out);
  // Open sessions first (what a clinician may be following), then the older ones, oldest first; the
  // streams of a session take turns.
  std::vector<Session*> order;
  for (auto& [key, s] : sessions_) order.push_back(&s);
  std::stable_partition(order.begin(), order.end(), [](const Session* s) { return s->open; });
  for (Session* s : order) {
    const std::size_t n = s->streams.size();
    std::size_t idle = 0;  // streams in a row that had nothing to send
    while (n > 0 && idle < n) {
      auto it = std::next(s->streams.begin(), static_cast<std::ptrdiff_t>(s->turn % n));
      s->turn = (s->turn + 1) % n;
      idle = send_batch(*s, it->first, it->second, now, out) ? 0 : idle + 1;
      if (!window_.can_send(o_.batch_bytes / 2) || paced_out(now)) return out;
    }
  }
  return out;
}

ForwarderStats Forwarder::stats() const {
  ForwarderStats st = stats_;
  st.sessions_pending = sessions_.size();
  for (const auto& [key, s] : sessions_)
    for (const auto& [name, x] : s.streams)
      st.outstanding += x.marked ? std::max<std::int64_t>(0, x.home_rows - x.rows_here) : x.home_rows;
  st.window = window_.window();
  st.in_flight = window_.in_flight();
  st.base_rtt = window_.base_rtt();
  st.queueing = window_.queueing();
  st.pace_bytes_s = pace_rate_;
  return st;
}

}  // namespace armtrack::link
