#include <armtrack/dds/clock.hpp>
#include <armtrack/link/compress.hpp>
#include <armtrack/link/inbox.hpp>
#include <armtrack/live/convert.hpp>

#include <algorithm>
#include <tuple>
#include <utility>

namespace armtrack::link {

Inbox::Inbox(const std::filesystem::path& db, std::uint64_t epoch) : sink_(db), epoch_(epoch) {}

armtrack_msg_LinkAck Inbox::ack(const std::string& patient, const std::string& session,
                                const std::string& stream, armtrack_msg_LinkAckState state) const {
  armtrack_msg_LinkAck a{};
  live::set_text(a.patient_id, patient);
  live::set_text(a.session_id, session);
  live::set_text(a.stream, stream);
  a.state = state;
  a.epoch = epoch_;
  a.t_ns = dds::now_ns();
  return a;
}

armtrack_msg_LinkAck Inbox::receive(const std::string& patient, const armtrack_msg_LinkBatch& b) {
  Queued q{patient,    b.session_id,
           b.stream,   b.kind,
           b.after,    b.last,
           b.rows,     b.codec,
           b.raw_size, std::vector<std::uint8_t>(b.payload._buffer, b.payload._buffer + b.payload._length)};
  auto a = ack(patient, b.session_id, b.stream, armtrack_msg_LINK_ACK_RECEIVED);
  a.batch_id = b.batch_id;
  std::lock_guard lk(mutex_);
  auto& p = patients_[patient];
  ++p.batches;
  p.payload_bytes += q.payload.size();
  queue_.push_back(std::move(q));
  return a;
}

void Inbox::note(const std::string& patient, const std::string& text) {
  std::lock_guard lk(mutex_);
  if (notes_.size() < 100) notes_.push_back("patient " + patient + ": " + text);
}

std::vector<std::string> Inbox::take_notes() {
  std::lock_guard lk(mutex_);
  return std::exchange(notes_, {});
}

std::vector<std::uint8_t> Inbox::payload_of(const Queued& q) {
  if (q.codec == armtrack_msg_LINK_CODEC_RAW) return q.payload;
  if (q.codec != armtrack_msg_LINK_CODEC_ZSTD)
    throw std::runtime_error("unknown codec " + std::to_string(q.codec) + " (expected 0 raw or 1 zstd)");
  return decompress(q.payload.data(), q.payload.size(), q.raw_size);
}

void Inbox::apply_manifest(const Queued& q, std::vector<armtrack_msg_LinkAck>& acks) {
  const auto raw = payload_of(q);
  const store::Manifest m = store::decode_manifest(raw.data(), raw.size());
  if (m.patient_id != q.patient || m.session_id != q.session_id)
    throw std::runtime_error("a manifest of " + m.patient_id + "/" + m.session_id + " on the partition of " +
                             q.patient + " (refused)");
  const auto r = sink_.apply(m);
  using V = store::ReplicationSink::Verdict;
  if (r.verdict == V::kMismatch)
    note(q.patient, "session " + m.session_id + " differs from the home's copy (" + r.detail +
                        "): emptied here, the home sends it again");
  {
    std::lock_guard lk(mutex_);
    auto& sc = sessions_[{q.patient, m.session_id}];
    for (const auto& d : m.streams) sc.streams[d.stream].first = d.rows;
    for (const auto& mk : r.marks) sc.streams[mk.stream].second = mk.rows;
    if (r.verdict == V::kComplete && !sc.complete) ++patients_[q.patient].sessions_completed;
    sc.complete = r.verdict == V::kComplete;
  }
  for (const auto& mk : r.marks) {
    auto a = ack(q.patient, m.session_id, mk.stream, armtrack_msg_LINK_ACK_COMMITTED);
    a.committed = mk.cursor;
    a.rows = static_cast<std::uint64_t>(mk.rows);
    acks.push_back(a);
  }
  for (const auto& s : r.resend)
    acks.push_back(ack(q.patient, m.session_id, s, armtrack_msg_LINK_ACK_RESEND));
  if (r.verdict == V::kComplete)
    acks.push_back(ack(q.patient, m.session_id, "", armtrack_msg_LINK_ACK_COMPLETE));
}

std::vector<armtrack_msg_LinkAck> Inbox::commit() {
  std::vector<Queued> work;
  {
    std::lock_guard lk(mutex_);
    work.swap(queue_);
  }
  std::vector<armtrack_msg_LinkAck> acks;
  std::vector<store::ReplicationSink::Incoming> rows;
  std::vector<const Queued*> of;
  for (const auto& q : work) {
    if (q.kind != armtrack_msg_LINK_ROWS) continue;
    try {
      rows.push_back({q.patient, q.session_id, q.stream, {q.after, q.last, q.rows, payload_of(q)}});
      if (q.rows == 0 && q.codec == armtrack_msg_LINK_CODEC_RAW) rows.back().batch.bytes.clear();
      of.push_back(&q);
    } catch (const std::exception& e) {
      note(q.patient, "a batch of " + q.stream + " of session " + q.session_id + " was refused: " + e.what());
    }
  }
  // Rows of sessions whose manifest is in this same round come after it: manifests first.
  for (const auto& q : work) {
    if (q.kind != armtrack_msg_LINK_MANIFEST) continue;
    try {
      apply_manifest(q, acks);
    } catch (const std::exception& e) {
      note(q.patient, "the manifest of session " + q.session_id + " was refused: " + e.what());
    }
  }
  const auto results = sink_.apply(rows);
  std::map<std::tuple<std::string, std::string, std::string>, armtrack_msg_LinkAck> last;  // one per stream
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& q = *of[i];
    const auto& r = results[i];
    if (!r.stored)
      note(q.patient, "a batch of " + q.stream + " of session " + q.session_id + " was refused: " + r.error);
    auto a = ack(q.patient, q.session_id, q.stream, armtrack_msg_LINK_ACK_COMMITTED);
    a.committed = r.mark.cursor;
    a.rows = static_cast<std::uint64_t>(r.mark.rows);
    last[{q.patient, q.session_id, q.stream}] = a;
    std::lock_guard lk(mutex_);
    patients_[q.patient].rows_stored += static_cast<std::uint64_t>(r.rows_added);
    sessions_[{q.patient, q.session_id}].streams[q.stream].second = r.mark.rows;
  }
  for (const auto& [k, a] : last) acks.push_back(a);
  return acks;
}

std::map<std::string, PatientCopy> Inbox::patients() const {
  std::lock_guard lk(mutex_);
  auto out = patients_;
  for (auto& [p, c] : out) {
    c.outstanding = 0;
    c.sessions_catching_up = 0;
  }
  for (const auto& [key, sc] : sessions_) {
    auto& c = out[key.first];
    if (sc.complete) continue;
    ++c.sessions_catching_up;
    for (const auto& [name, n] : sc.streams) c.outstanding += std::max<std::int64_t>(0, n.first - n.second);
  }
  return out;
}

}  // namespace armtrack::link
