// Manifests' encoding, and where each session's copy stands.
#include <armtrack/store/replication.hpp>

#include <cstring>

#include "replication_common.hpp"
#include "sqlite_util.hpp"

namespace armtrack::store {
using detail::Reader;

namespace {
constexpr std::uint8_t kManifestMagic[3] = {'A', 'M', 1};  // manifest, encoding version 1
constexpr std::uint64_t kMaxStreams = 1024;
constexpr std::uint64_t kMaxRowBytes = 1u << 20;

void put_bytes(std::vector<std::uint8_t>& out, const std::vector<std::uint8_t>& b) {
  detail::put_varint(out, b.size());
  out.insert(out.end(), b.begin(), b.end());
}

std::vector<std::uint8_t> get_bytes(Reader& in) {
  const std::uint64_t n = in.varint();
  if (n > kMaxRowBytes) throw StoreError("malformed manifest: " + std::to_string(n) + " bytes of rows");
  const auto* p = in.bytes(static_cast<std::size_t>(n));
  return std::vector<std::uint8_t>(p, p + n);
}
}  // namespace

std::vector<std::uint8_t> encode(const Manifest& m) {
  std::vector<std::uint8_t> out(kManifestMagic, kManifestMagic + 3);
  detail::put_text(out, m.patient_id);
  detail::put_text(out, m.session_id);
  out.push_back(static_cast<std::uint8_t>(m.status));
  out.push_back(m.final ? 1 : 0);
  put_bytes(out, m.session_row);
  put_bytes(out, m.track_rows);
  detail::put_varint(out, m.streams.size());
  for (const auto& d : m.streams) {
    detail::put_text(out, d.stream);
    detail::put_varint(out, static_cast<std::uint64_t>(d.rows));
    detail::put_u64(out, d.checksum);
    detail::put_varint(out, static_cast<std::uint64_t>(d.last));
  }
  return out;
}

Manifest decode_manifest(const std::uint8_t* data, std::size_t size) {
  Reader in(data, size);
  if (std::memcmp(in.bytes(3), kManifestMagic, 3) != 0)
    throw StoreError("malformed manifest: not an armtrack manifest (or another encoding version)");
  Manifest m;
  m.patient_id = in.text();
  m.session_id = in.text();
  const std::uint8_t status = in.byte();
  if (status > static_cast<std::uint8_t>(SessionStatus::kInterrupted))
    throw StoreError("malformed manifest: session status " + std::to_string(status));
  m.status = static_cast<SessionStatus>(status);
  m.final = in.byte() != 0;
  m.session_row = get_bytes(in);
  m.track_rows = get_bytes(in);
  const std::uint64_t n = in.varint();
  if (n > kMaxStreams) throw StoreError("malformed manifest: " + std::to_string(n) + " streams");
  for (std::uint64_t i = 0; i < n; ++i) {
    StreamDigest d;
    d.stream = in.text();
    if (!detail::stream_table(d.stream)) throw StoreError("malformed manifest: stream '" + d.stream + "'");
    d.rows = static_cast<std::int64_t>(in.varint());
    d.checksum = in.u64();
    d.last = static_cast<std::int64_t>(in.varint());
    m.streams.push_back(std::move(d));
  }
  if (!in.done()) throw StoreError("malformed manifest: bytes after its end");
  return m;
}

std::map<SessionKey, LinkState> link_states(const Database& db) {
  std::map<SessionKey, LinkState> out;
  try {
    detail::Statement in(db.handle(), R"sql(
      SELECT l.session, l.state, (SELECT CASE WHEN min(i.home_rows) < 0 THEN -1
                                         ELSE sum(max(0, i.home_rows - i.rows)) END
                                  FROM link_inbound i WHERE i.session = l.session)
      FROM link_sessions l)sql");
    while (in.step())
      out[in.i64(0)] = {in.i64(0), true, in.text(1) == "complete", in.is_null(2) ? -1 : in.i64(2)};
    detail::Statement outbound(db.handle(), "SELECT DISTINCT session FROM link_outbound");
    while (outbound.step()) out[outbound.i64(0)] = {outbound.i64(0), false, true, 0};
  } catch (const StoreError&) {
    out.clear();  // a store of schema 1 (read only): no link tables, nothing to say
  }
  return out;
}

}  // namespace armtrack::store
