// states.csv: the estimator's output, one row per IMU sample. The first twelve columns are fixed by
// issue 3; the extras (shoulder, velocity, wrist covariance, flags, elbow covariance, the undecided-root
// flag) follow and are optional on reading.
#include <armtrack/io/session_folder.hpp>

#include <array>

#include "csv.hpp"

namespace armtrack::io {
namespace {

using detail::CsvReader;
using detail::CsvWriter;

constexpr std::array<std::string_view, 12> kFixed = {
    "t",         "wx",           "wy",  "wz", "ex", "ey", "ez", "flexion_deg", "elevation_deg",
    "plane_deg", "rotation_deg", "mode"};
// Extras after the fixed columns, in this order; optional when reading (a missing one reads as 0).
constexpr std::array<std::string_view, 22> kExtras = {"sx",
                                                      "sy",
                                                      "sz",
                                                      "vx",
                                                      "vy",
                                                      "vz",
                                                      "cov_xx",
                                                      "cov_xy",
                                                      "cov_xz",
                                                      "cov_yy",
                                                      "cov_yz",
                                                      "cov_zz",
                                                      "vision_used",
                                                      "outlier_rejected",
                                                      "constraint_residual_m",
                                                      "elbow_cov_xx",
                                                      "elbow_cov_xy",
                                                      "elbow_cov_xz",
                                                      "elbow_cov_yy",
                                                      "elbow_cov_yz",
                                                      "elbow_cov_zz",
                                                      "ambiguous"};
constexpr std::size_t kNumExtras = kExtras.size();

struct Mode2Name {
  est::Mode mode;
  std::string_view name;
};
constexpr Mode2Name kModes[] = {{est::Mode::kFused, "fused"},
                                {est::Mode::kOccluded, "occluded"},
                                {est::Mode::kInertial, "inertial"},
                                {est::Mode::kDeterministic, "deterministic"}};

}  // namespace

std::string_view mode_name(est::Mode mode) {
  for (const auto& m : kModes)
    if (m.mode == mode) return m.name;
  return "fused";
}

std::optional<est::Mode> parse_mode(std::string_view name) {
  for (const auto& m : kModes)
    if (m.name == name) return m.mode;
  return std::nullopt;
}

std::string states_csv_header() {
  std::string h;
  for (const auto& n : kFixed) h += std::string(n) + ",";
  for (std::size_t i = 0; i < kNumExtras; ++i) h += std::string(kExtras[i]) + (i + 1 < kNumExtras ? "," : "");
  return h;
}

std::vector<est::ArmEstimate> read_states_csv(const std::filesystem::path& file) {
  CsvReader csv(file);
  std::array<int, kFixed.size()> c{};
  for (std::size_t i = 0; i < kFixed.size(); ++i) c[i] = csv.require(kFixed[i]);
  std::array<int, kNumExtras> x{};
  for (std::size_t i = 0; i < kNumExtras; ++i) x[i] = csv.find(kExtras[i]);
  const auto opt = [&](std::size_t i, double fallback) {
    return x[i] >= 0 && !csv.empty(x[i]) ? csv.number(x[i], kExtras[i]) : fallback;
  };
  std::vector<est::ArmEstimate> rows;
  rows.reserve(csv.estimated_rows());
  while (csv.next_row()) {
    est::ArmEstimate s;
    s.t = csv.number(c[0], "time, s");
    csv.check_time_increasing(s.t, c[0]);
    s.p_wrist_W = {csv.number(c[1], "wx, m"), csv.number(c[2], "wy, m"), csv.number(c[3], "wz, m")};
    s.p_elbow_W = {csv.number(c[4], "ex, m"), csv.number(c[5], "ey, m"), csv.number(c[6], "ez, m")};
    s.angles.elbow_flexion_deg = csv.number(c[7], "flexion_deg");
    s.angles.shoulder_elevation_deg = csv.number(c[8], "elevation_deg");
    s.angles.shoulder_plane_deg = csv.number(c[9], "plane_deg");
    s.angles.shoulder_rotation_deg = csv.number(c[10], "rotation_deg");
    const auto mode = parse_mode(csv.text(c[11]));
    if (!mode) csv.fail(c[11], "a mode (fused, occluded, inertial or deterministic)", csv.text(c[11]));
    s.mode = *mode;
    s.p_shoulder_W = {opt(0, 0.0), opt(1, 0.0), opt(2, 0.0)};
    s.v_wrist_W = {opt(3, 0.0), opt(4, 0.0), opt(5, 0.0)};
    const auto symmetric = [&](std::size_t i) {
      const double xx = opt(i, 0.0), xy = opt(i + 1, 0.0), xz = opt(i + 2, 0.0), yy = opt(i + 3, 0.0),
                   yz = opt(i + 4, 0.0), zz = opt(i + 5, 0.0);
      Eigen::Matrix3d P;
      P << xx, xy, xz, xy, yy, yz, xz, yz, zz;
      return P;
    };
    s.cov_wrist_W = symmetric(6);
    s.vision_used = opt(12, 0.0) != 0.0;
    s.outlier_rejected = opt(13, 0.0) != 0.0;
    s.constraint_residual_m = opt(14, 0.0);
    s.cov_elbow_W = symmetric(15);
    s.ambiguous = opt(21, 0.0) != 0.0;
    rows.push_back(s);
  }
  return rows;
}

void write_states_csv(const std::filesystem::path& file, const std::vector<est::ArmEstimate>& rows) {
  CsvWriter out(file);
  out.header(states_csv_header());
  for (const auto& r : rows) {
    out.number(r.t);
    for (int i = 0; i < 3; ++i) out.number(r.p_wrist_W[i]);
    for (int i = 0; i < 3; ++i) out.number(r.p_elbow_W[i]);
    out.number(r.angles.elbow_flexion_deg);
    out.number(r.angles.shoulder_elevation_deg);
    out.number(r.angles.shoulder_plane_deg);
    out.number(r.angles.shoulder_rotation_deg);
    out.cell(mode_name(r.mode));
    for (int i = 0; i < 3; ++i) out.number(r.p_shoulder_W[i]);
    for (int i = 0; i < 3; ++i) out.number(r.v_wrist_W[i]);
    const auto upper = [&](const Eigen::Matrix3d& P) {
      for (const double v : {P(0, 0), P(0, 1), P(0, 2), P(1, 1), P(1, 2), P(2, 2)}) out.number(v);
    };
    upper(r.cov_wrist_W);
    out.integer(r.vision_used ? 1 : 0);
    out.integer(r.outlier_rejected ? 1 : 0);
    out.number(r.constraint_residual_m);
    upper(r.cov_elbow_W);
    out.integer(r.ambiguous ? 1 : 0);
    out.end_row();
  }
  out.flush();
}

}  // namespace armtrack::io
