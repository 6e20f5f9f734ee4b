// Accuracy figures of states against truth (see evaluation.hpp).
#include <armtrack/io/evaluation.hpp>
#include <armtrack/io/session_folder.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace armtrack::io {
namespace {

constexpr double kCm = 100.0;

// Accumulates per-axis sums and the 3D errors of one joint.
struct Accumulator {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  std::vector<double> norms;

  void add(const Eigen::Vector3d& err_m) {
    const Eigen::Vector3d e = err_m * kCm;
    sum += e;
    sum_sq += e.cwiseProduct(e);
    norms.push_back(e.norm());
  }

  JointError finish() {
    JointError out;
    const auto n = static_cast<double>(norms.size());
    double sq = 0.0;
    for (const double x : norms) sq += x * x;
    for (int i = 0; i < 3; ++i) {
      out.mean_cm[i] = sum[i] / n;
      out.std_cm[i] = std::sqrt(std::max(0.0, sum_sq[i] / n - out.mean_cm[i] * out.mean_cm[i]));
    }
    out.rmse_cm = std::sqrt(sq / n);
    std::sort(norms.begin(), norms.end());
    const auto rank = static_cast<std::size_t>(std::ceil(0.99 * n));
    out.p99_cm = norms[std::clamp<std::size_t>(rank, 1, norms.size()) - 1];
    out.max_cm = norms.back();
    return out;
  }
};

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

}  // namespace

bool interpolate_truth(const std::vector<est::TruthSample>& truth, double t, double max_gap_s,
                       est::TruthSample& out) {
  if (truth.empty() || t < truth.front().t || t > truth.back().t) return false;
  auto hi = std::lower_bound(truth.begin(), truth.end(), t,
                             [](const est::TruthSample& s, double tt) { return s.t < tt; });
  if (hi->t == t) {
    out = *hi;
    return true;
  }
  const auto lo = hi - 1;
  if (hi->t - lo->t > max_gap_s) return false;
  const double a = (t - lo->t) / (hi->t - lo->t);
  out.t = t;
  out.p_shoulder_W = (1.0 - a) * lo->p_shoulder_W + a * hi->p_shoulder_W;
  out.p_elbow_W = (1.0 - a) * lo->p_elbow_W + a * hi->p_elbow_W;
  out.p_wrist_W = (1.0 - a) * lo->p_wrist_W + a * hi->p_wrist_W;
  return true;
}

Evaluation evaluate(const std::vector<est::ArmEstimate>& states, const std::vector<est::TruthSample>& truth,
                    const EvalOptions& options) {
  Evaluation e;
  e.states = states.size();
  Accumulator wrist;
  Accumulator elbow;
  const double t_start = states.empty() ? 0.0 : states.front().t + options.skip_first_s;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const auto& s = states[i];
    if (i > 0) e.max_state_gap_s = std::max(e.max_state_gap_s, s.t - states[i - 1].t);
    est::TruthSample ref;
    if (s.t < t_start || !interpolate_truth(truth, s.t, options.max_truth_gap_s, ref)) continue;
    if (e.evaluated == 0) e.t_first = s.t;
    e.t_last = s.t;
    ++e.evaluated;
    ++e.modes[static_cast<std::size_t>(s.mode)];
    wrist.add(s.p_wrist_W - ref.p_wrist_W);
    elbow.add(s.p_elbow_W - ref.p_elbow_W);
  }
  if (e.evaluated == 0)
    throw std::invalid_argument("eval: expected states inside the truth's time span, got none of " +
                                std::to_string(states.size()));
  e.wrist = wrist.finish();
  e.elbow = elbow.finish();
  return e;
}

std::string format_eval_table(const Evaluation& e, std::string_view title) {
  std::string out = std::string(title) + "  (" + std::to_string(e.evaluated) + " states, t " +
                    fmt("%.2f", e.t_first) + " .. " + fmt("%.2f", e.t_last) +
                    " s; error = estimate - truth)\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-8s %-24s %-24s %-24s %10s %10s %10s\n", "joint",
                "X coordinate error (cm)", "Y coordinate error (cm)", "Z coordinate error (cm)", "3D RMSE",
                "3D p99", "3D max");
  out += line;
  for (const auto& [name, j] :
       {std::pair<const char*, const JointError&>{"wrist", e.wrist}, {"elbow", e.elbow}}) {
    std::string cells[3];
    for (int i = 0; i < 3; ++i) cells[i] = fmt("%.2f", j.mean_cm[i]) + "/" + fmt("%.2f", j.std_cm[i]);
    std::snprintf(line, sizeof line, "%-8s %-24s %-24s %-24s %10.2f %10.2f %10.2f\n", name, cells[0].c_str(),
                  cells[1].c_str(), cells[2].c_str(), j.rmse_cm, j.p99_cm, j.max_cm);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "modes: fused %zu, occluded %zu, inertial %zu, deterministic %zu; longest gap "
                "between states %.3f s\n",
                e.modes[0], e.modes[1], e.modes[2], e.modes[3], e.max_state_gap_s);
  out += line;
  return out;
}

std::string format_eval_json(const Evaluation& e) {
  using Json = nlohmann::ordered_json;
  const auto joint = [](const JointError& j) {
    Json o = Json::object();
    const char* axes[3] = {"x", "y", "z"};
    for (std::size_t i = 0; i < 3; ++i) {
      o[std::string("mean_") + axes[i] + "_cm"] = j.mean_cm[i];
      o[std::string("std_") + axes[i] + "_cm"] = j.std_cm[i];
    }
    o["rmse_cm"] = j.rmse_cm;
    o["p99_cm"] = j.p99_cm;
    o["max_cm"] = j.max_cm;
    return o;
  };
  Json modes = Json::object();
  for (std::size_t m = 0; m < e.modes.size(); ++m) modes[mode_name(static_cast<est::Mode>(m))] = e.modes[m];
  const Json o = {{"wrist", joint(e.wrist)},
                  {"elbow", joint(e.elbow)},
                  {"states", e.states},
                  {"evaluated", e.evaluated},
                  {"t_first", e.t_first},
                  {"t_last", e.t_last},
                  {"max_state_gap_s", e.max_state_gap_s},
                  {"modes", modes}};
  return o.dump();
}

}  // namespace armtrack::io
