// armtrack orient: the orientation filter over a raw IMU recording -> interchange imu.csv.
#include <armtrack/imu/orientation.hpp>
#include <armtrack/imu/raw_table.hpp>
#include <armtrack/io/session_folder.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace {

constexpr const char* kUsage =
    "usage: armtrack orient RAW.csv[.gz] [--no-mag] [--latency S] [--tau-acc S] -o imu.csv\n\n"
    "Computes the orientation of a raw IMU recording (VQF-like filter: accelerometer correction in a\n"
    "low-pass-filtered inertial frame, gyroscope bias estimated online in motion and at rest) and writes\n"
    "the interchange imu.csv (t,qw,qx,qy,qz,ax,ay,az,gx,gy,gz[,mx,my,mz]).\n"
    "RAW.csv needs a header with at least t,gx,gy,gz,ax,ay,az (s, rad/s, m/s^2), optionally mx,my,mz\n"
    "(any unit); other columns are ignored; gzip'ed files are read directly. A bad row (a cell that is\n"
    "not a number, a missing cell, t not after the previous row's) is skipped with a warning naming\n"
    "its line and column; the filter bridges the gap with the next good row. A sample with no finite\n"
    "magnetometer cells is filtered without the magnetometer.\n"
    "  --no-mag      ignore the magnetometer: heading is gyro-integrated (arbitrary start)\n"
    "  --latency S   sensor output delay to compensate, s (default: half the sample period)\n"
    "  --tau-acc S   accelerometer low-pass time constant, s (default 3)\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace armtrack;
  std::string in, out;
  bool no_mag = false;
  double latency = -1;
  imu::VqfParams params;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw std::runtime_error("expected a value after " + a);
        return argv[++i];
      };
      auto number = [&]() {
        const std::string v = next();
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0' || !std::isfinite(x))
          throw std::runtime_error(a + " expected a number (seconds), got '" + v + "'");
        return x;
      };
      if (a == "-h" || a == "--help") {
        std::fputs(kUsage, stdout);
        return 0;
      } else if (a == "-o")
        out = next();
      else if (a == "--no-mag")
        no_mag = true;
      else if (a == "--latency")
        latency = number();
      else if (a == "--tau-acc")
        params.tau_acc_s = number();
      else if (!a.empty() && a[0] == '-')
        throw std::runtime_error("unknown option " + a);
      else if (in.empty())
        in = a;
      else
        throw std::runtime_error("unexpected argument " + a);
    }
    if (in.empty() || out.empty()) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    const imu::RawImu raw = imu::raw_imu_from_table(imu::read_table(in, true), true);
    constexpr size_t kShown = 10;  // warnings printed one by one; the rest are counted
    for (size_t i = 0; i < raw.skipped.size() && i < kShown; ++i)
      std::fprintf(stderr, "warning: %s:%zu:%zu: %s (row skipped)\n", in.c_str(), raw.skipped[i].line,
                   raw.skipped[i].column, raw.skipped[i].what.c_str());
    if (raw.skipped.size() > kShown)
      std::fprintf(stderr, "warning: %s: %zu more rows skipped\n", in.c_str(), raw.skipped.size() - kShown);
    if (raw.t.size() < 2)
      throw std::runtime_error(in + ": expected at least 2 good samples, got " +
                               std::to_string(raw.t.size()));
    // The sample period: the median step, so that a gap (a skipped or lost row) does not stretch it.
    std::vector<double> steps(raw.t.size() - 1);
    for (size_t k = 1; k < raw.t.size(); ++k) steps[k - 1] = raw.t[k] - raw.t[k - 1];
    std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2),
                     steps.end());
    const double ts = steps[steps.size() / 2];
    params.output_lead_s = latency >= 0 ? latency : 0.5 * ts;
    const bool mag = !no_mag && !raw.mag.empty();
    imu::VqfFilter f(ts, params);
    std::vector<est::ImuMeasurement> rows(raw.t.size());
    size_t bridged = 0;
    for (size_t k = 0; k < raw.t.size(); ++k) {
      // The filter steps at a fixed period: a gap of n periods is n steps with this sample's rates.
      const long n_steps = k == 0 ? 1 : std::max(1L, std::lround((raw.t[k] - raw.t[k - 1]) / ts));
      bridged += static_cast<size_t>(n_steps - 1);
      const bool field = mag && raw.mag[k].allFinite();
      for (long i = 0; i < n_steps; ++i) {
        if (field)
          f.update(raw.gyr[k], raw.acc[k], raw.mag[k]);
        else
          f.update(raw.gyr[k], raw.acc[k]);
      }
      est::ImuMeasurement& m = rows[k];
      m.t = raw.t[k];
      m.q_W_B = mag ? f.quat9d() : f.quat6d();
      m.f_B = raw.acc[k];
      m.omega_B = raw.gyr[k];
      if (!raw.mag.empty() && raw.mag[k].allFinite()) m.m_B = raw.mag[k];
    }
    io::write_imu_csv(out, rows);
    const Eigen::Vector3d b = f.bias() * 180.0 / M_PI;
    std::fprintf(
        stderr,
        "%s: %zu samples at %.3f Hz, %s, latency %.2f ms; final gyro bias %.3f %.3f %.3f deg/s; %zu rows "
        "skipped, %zu missing samples bridged\n",
        out.c_str(), rows.size(), 1.0 / ts, mag ? "9D (magnetometer heading)" : "6D (no magnetometer)",
        params.output_lead_s * 1e3, b.x(), b.y(), b.z(), raw.skipped.size(), bridged);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armtrack orient: %s\n", e.what());
    return 1;
  }
}
