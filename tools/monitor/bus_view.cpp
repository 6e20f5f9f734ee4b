#include "bus_view.hpp"

#include <armtrack/live/session.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace armtrack::monitor {

namespace {
// A writer silent this long is shown as gone and no longer counted for rate alarms (its end is
// reported by liveliness and deadline statuses instead).
constexpr int64_t kGoneNs = 3'000'000'000;

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}
}  // namespace

void BusView::on_sample(const WriterKey& key, double expected_rate_hz, int64_t t_meas_ns, int64_t now_ns,
                        const uint64_t* sequence) {
  auto& w = writers_[key];
  w.stats.expected_rate_hz = expected_rate_hz;
  if (w.stats.samples == 0) w.stats.rate.reset(period_start_ns_ ? period_start_ns_ : now_ns);
  ++w.stats.samples;
  w.stats.rate.tick();
  w.last_receipt_ns = now_ns;
  if (sequence) {
    if (w.have_sequence && *sequence > w.last_sequence + 1)
      w.stats.samples_lost += *sequence - w.last_sequence - 1;
    w.last_sequence = *sequence;
    w.have_sequence = true;
  }
  if (t_meas_ns > 0)
    w.stats.latency_us.add(static_cast<double>(session_clock(key.patient, now_ns) - t_meas_ns) * 1e-3);
}

int64_t BusView::session_clock(const std::string& patient, int64_t wall_ns) const {
  const auto it = sessions_.find(patient);
  return it == sessions_.end() ? wall_ns : live::session_clock_ns(it->second, wall_ns);
}

void BusView::end_period(int64_t now_ns) {
  for (auto& [key, w] : writers_) {
    w.last_rate_hz = w.stats.rate.rate(now_ns);
    const bool have = w.stats.latency_us.count() > 0;
    w.last_p50_us = have ? w.stats.latency_us.percentile(0.5) : NAN;
    w.last_p99_us = have ? w.stats.latency_us.percentile(0.99) : NAN;
    w.last_max_us = have ? w.stats.latency_us.max() : NAN;
    w.stats.rate.reset(now_ns);
    w.stats.latency_us.clear();
  }
  period_start_ns_ = now_ns;
}

Alarm BusView::alarms() {
  Alarm a;
  auto add = [&](const std::string& why) {
    a.any = true;
    a.why += (a.why.empty() ? "" : "; ") + why;
  };
  for (const auto& [key, w] : writers_) {
    const bool gone = period_start_ns_ - w.last_receipt_ns > kGoneNs;
    if (!gone && w.stats.expected_rate_hz > 0 && w.last_rate_hz < 0.8 * w.stats.expected_rate_hz)
      add(key.topic + " " + key.patient + "/" + key.source + " rate " + num(w.last_rate_hz) +
          " Hz < 80% of " + num(w.stats.expected_rate_hz));
  }
  for (const auto& [name, t] : topics_) {
    auto& seen = deadline_seen_[name];
    if (t.deadline_missed > seen) add(name + " deadline missed " + std::to_string(t.deadline_missed - seen));
    seen = t.deadline_missed;
    if (t.not_alive_writers > 0)
      add(name + " liveliness lost (" + std::to_string(t.not_alive_writers) + " writer)");
  }
  for (const auto& [key, h] : health_)
    if (h.alarms != 0) add(std::string(h.node) + " reports alarm on " + h.topic + ": " + h.status);
  return a;
}

std::string BusView::table(int64_t now_ns) const {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%-20s %-10s %-10s %7s %6s %8s %6s %11s %8s %8s %8s\n", "TOPIC", "PATIENT",
                "SOURCE", "RATE", "EXP", "SAMPLES", "LOST", "STATE", "LAT50ms", "LAT99ms", "MAXms");
  o << line;
  for (const auto& [key, w] : writers_) {
    const bool gone = now_ns - w.last_receipt_ns > kGoneNs;
    std::snprintf(line, sizeof line, "%-20s %-10s %-10s %7.1f %6.1f %8llu %6llu %11s %8.3f %8.3f %8.3f\n",
                  key.topic.c_str(), key.patient.c_str(), key.source.c_str(), w.last_rate_hz,
                  w.stats.expected_rate_hz, static_cast<unsigned long long>(w.stats.samples),
                  static_cast<unsigned long long>(w.stats.samples_lost), gone ? "gone" : "publishing",
                  w.last_p50_us * 1e-3, w.last_p99_us * 1e-3, w.last_max_us * 1e-3);
    o << line;
  }
  o << "\nREADER QOS           matched alive not-alive deadline-missed lost rejected\n";
  for (const auto& [name, t] : topics_) {
    std::snprintf(line, sizeof line, "%-20s %7u %5u %9u %15llu %4llu %8llu\n", name.c_str(), t.matched,
                  t.alive_writers, t.not_alive_writers, static_cast<unsigned long long>(t.deadline_missed),
                  static_cast<unsigned long long>(t.lost), static_cast<unsigned long long>(t.rejected));
    o << line;
  }
  bool links = false;  // the home-to-hospital link's state per patient (NodeHealth of node "link")
  for (const auto& [k, h] : health_) {
    if (std::string(h.topic) != "armtrack/link") continue;
    if (!links) o << "\nLINK         PATIENT    NODE        ALIVE OUTSTANDING STATUS\n";
    links = true;
    std::snprintf(line, sizeof line, "%-12s %-10s %-11s %-5s %11llu %s\n", "", h.patient_id, h.node,
                  h.alive ? "yes" : "no", static_cast<unsigned long long>(h.link_outstanding), h.status);
    o << line;
  }
  if (!health_.empty()) {
    o << "\nNODE HEALTH  TOPIC                PATIENT    R/W    RATE   EXP  SAMPLES  REJ  LOST  DLMISS ALARM "
         "STATUS\n";
    for (const auto& [k, h] : health_) {
      std::snprintf(line, sizeof line, "%-12s %-20s %-10s %-3s %7.1f %5.0f %8llu %4llu %5llu %7llu %5u %s\n",
                    h.node, h.topic, h.patient_id, h.reader ? "R" : "W", h.rate_hz, h.expected_rate_hz,
                    static_cast<unsigned long long>(h.samples),
                    static_cast<unsigned long long>(h.samples_rejected),
                    static_cast<unsigned long long>(h.samples_lost),
                    static_cast<unsigned long long>(h.deadline_missed), h.alarms, h.status);
      o << line;
    }
    o << lookalike_lines();
  }
  return o.str();
}

// Issue 17: a vision node that sees other objects of the band's colour says how many and where the
// largest is; the monitor shows it on its own line, for people watching (not an alarm: the node
// never takes one for the band, but the user should move it away).
std::string BusView::lookalike_lines() const {
  std::string out;
  char line[256];
  for (const auto& [k, h] : health_) {
    if (h.lookalike_count == 0) continue;
    const double* b = h.lookalike_box_px;
    std::snprintf(line, sizeof line,
                  "%s %s %s: %u other object%s of the band's colour in view, largest at "
                  "(%.0f, %.0f), %.0fx%.0f px\n",
                  out.empty() ? "\nLOOK-ALIKES " : "            ", h.node, h.patient_id, h.lookalike_count,
                  h.lookalike_count == 1 ? "" : "s", b[0] + b[2] / 2, b[1] + b[3] / 2, b[2], b[3]);
    out += line;
  }
  return out;
}

std::string BusView::json(int64_t now_ns) const {
  using Json = nlohmann::ordered_json;
  // Percentiles of a period without samples are NaN: nlohmann writes them as null.
  Json writers = Json::array(), topics = Json::array(), health = Json::array();
  for (const auto& [key, w] : writers_)
    writers.push_back({{"topic", key.topic},
                       {"patient", key.patient},
                       {"source", key.source},
                       {"publication", key.publication},
                       {"rate_hz", w.last_rate_hz},
                       {"expected_rate_hz", w.stats.expected_rate_hz},
                       {"samples", w.stats.samples},
                       {"samples_lost", w.stats.samples_lost},
                       {"gone", now_ns - w.last_receipt_ns > kGoneNs},
                       {"latency_p50_us", w.last_p50_us},
                       {"latency_p99_us", w.last_p99_us},
                       {"latency_max_us", w.last_max_us}});
  for (const auto& [name, t] : topics_)
    topics.push_back({{"topic", name},
                      {"matched", t.matched},
                      {"alive_writers", t.alive_writers},
                      {"not_alive_writers", t.not_alive_writers},
                      {"deadline_missed", t.deadline_missed},
                      {"samples_lost", t.lost},
                      {"samples_rejected", t.rejected}});
  for (const auto& [k, h] : health_)
    health.push_back(
        {{"node", std::string(h.node)},
         {"topic", std::string(h.topic)},
         {"patient", std::string(h.patient_id)},
         {"reader", h.reader},
         {"rate_hz", h.rate_hz},
         {"samples", h.samples},
         {"samples_rejected", h.samples_rejected},
         {"samples_lost", h.samples_lost},
         {"deadline_missed", h.deadline_missed},
         {"alive", h.alive},
         {"latency_p50_us", h.latency_p50_us},
         {"latency_p99_us", h.latency_p99_us},
         {"alarms", h.alarms},
         {"link_outstanding", h.link_outstanding},
         {"status", std::string(h.status)},
         {"lookalike_count", h.lookalike_count},
         {"lookalike_box_px",
          {h.lookalike_box_px[0], h.lookalike_box_px[1], h.lookalike_box_px[2], h.lookalike_box_px[3]}}});
  const Json o = {{"t_ns", now_ns}, {"writers", writers}, {"topics", topics}, {"health", health}};
  // A status string from the bus is not trusted to be UTF-8: bad bytes are replaced, never thrown on.
  return o.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace armtrack::monitor
