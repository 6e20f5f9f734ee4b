// camera.yaml and subject.yaml, exactly the keys of issue 3: read with libyaml (yaml_tree.hpp), written
// with cv::FileStorage (what OpenCV's own tools read). Errors name the line of the offending key.
#include <armtrack/io/session_folder.hpp>

#include <Eigen/SVD>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>

#include "csv.hpp"
#include "yaml_tree.hpp"

namespace armtrack::io {
namespace {

using detail::format_error;

bool blank_or_comment(std::string_view l) {
  const std::size_t i = l.find_first_not_of(" \t\r");
  return i == std::string_view::npos || l[i] == '#';
}

// Both files are one map of "key: value" lines, optionally after "%YAML:1.0" and "---" lines (what
// write_*_yaml writes). OpenCV 4.6's parser loops for ever on some texts of other shapes: a second
// document that does not start with "---" (after "...", or after a first document begun on the
// "---" line and ended by a less indented line). The files are read with libyaml now, but the shape
// is still checked on the raw text first: its refusals name the line in the files' own terms.
// Returns normally when the text has that shape.
void check_one_document(const std::filesystem::path& file, std::string_view text) {
  const std::string_view expected = "one YAML map of 'key: value' lines (after '%YAML:1.0' and '---')";
  if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos)
    throw format_error(file,
                       static_cast<std::size_t>(
                           std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n')) +
                           1,
                       1, "a text file", "a NUL byte");
  enum class State { kHead, kDashes, kBody, kEnded } state = State::kHead;
  std::size_t line = 0;
  for (std::size_t pos = 0; pos <= text.size(); ++line) {
    const std::size_t nl = std::min(text.find('\n', pos), text.size());
    const std::string_view l = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (blank_or_comment(l)) continue;
    const auto refuse = [&](std::string_view got) { throw format_error(file, line + 1, 1, expected, got); };
    const bool dashes = l.substr(0, 3) == "---", dots = l.substr(0, 3) == "...";
    if (state == State::kBody && (dashes || dots)) {
      if (dashes) refuse("a second document ('---')");
      state = State::kEnded;
    } else if (state == State::kEnded) {
      refuse("more text after the document's end ('...')");
    } else if (state != State::kBody && l[0] == '%') {
      if (state == State::kDashes) refuse("a directive after '---'");
    } else if (state != State::kBody && dashes) {
      if (state == State::kDashes) refuse("a second '---'");
      if (!blank_or_comment(l.substr(3))) refuse("text after '---' on its line");
      state = State::kDashes;
    } else if (state != State::kBody) {
      if (!std::isalnum(static_cast<unsigned char>(l[0])) && l[0] != '_')
        refuse("a line that does not start with a key at column 1");
      state = State::kBody;
    }
  }
}

/// One YAML file parsed (yaml_tree.hpp), for reading values with located errors. Values are typed
/// as OpenCV's FileStorage types them, so that what write_*_yaml writes reads back: an unquoted
/// scalar that is an integer is an integer, one that is a number (".Inf" and ".NaN" too) a real,
/// anything else a string.
class YamlFile {
 public:
  explicit YamlFile(std::filesystem::path file)
      : file_(std::move(file)), text_(detail::read_whole_file(file_)) {
    check_one_document(file_, text_);
    root_ = detail::parse_yaml(file_, text_);
    std::size_t lines = 1;
    for (char c : text_) lines += c == '\n';
    end_line_ = lines;
  }

  [[noreturn]] void fail(std::string_view key, std::string_view expected, std::string_view got) const {
    std::size_t line = end_line_;  // a missing key: the end of the file
    for (std::size_t i = 0; i < root_.keys.size(); ++i)
      if (root_.keys[i] == key) line = root_.key_lines[i];
    throw format_error(file_, line, 1, "'" + std::string(key) + "' as " + std::string(expected), got);
  }

  const detail::YamlNode& node(std::string_view key, std::string_view expected) const {
    const detail::YamlNode* n = root_.find(key);
    if (!n) fail(key, expected, "no such key");
    return *n;
  }
  bool has(std::string_view key) const { return root_.find(key) != nullptr; }

  double real(std::string_view key) const {
    const auto& n = node(key, "a number");
    const auto v = number(n);
    if (!v) fail(key, "a number", describe(n));
    return *v;
  }

  int integer(std::string_view key) const {
    const auto& n = node(key, "an integer");
    const auto v = integer(n);
    if (!v) fail(key, "an integer", describe(n));
    return *v;
  }

  std::string string(std::string_view key) const {
    const auto& n = node(key, "a string");
    if (n.kind != detail::YamlNode::Kind::kScalar || number(n) || n.value.empty())
      fail(key, "a string", describe(n));
    return n.value;
  }

  /// A ROWSxCOLS matrix as cv::FileStorage writes it (a map of rows, cols, dt and data, tagged
  /// !!opencv-matrix) or a plain list of numbers. A 3x1 vector written as 1x3 (or the reverse) is
  /// the same thing: both are accepted.
  Eigen::MatrixXd matrix(std::string_view key, int rows, int cols) const {
    using Kind = detail::YamlNode::Kind;
    const std::string expected = "a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix";
    const auto& n = node(key, expected);
    const detail::YamlNode* data = &n;
    char dt = 'd';
    if (n.kind == Kind::kMap) {
      const auto* nr = n.find("rows");
      const auto* nc = n.find("cols");
      const auto ro = nr ? integer(*nr) : std::nullopt, co = nc ? integer(*nc) : std::nullopt;
      if (!ro || !co) fail(key, expected, "a map without integer 'rows' and 'cols'");
      const int r = ro.value_or(0), c = co.value_or(0);
      const bool vector = rows == 1 || cols == 1;
      if (!((r == rows && c == cols) ||
            (vector && ((r == 1 && c == rows * cols) || (c == 1 && r == rows * cols)))))
        fail(key, expected, std::to_string(r) + "x" + std::to_string(c));
      if (const auto* t = n.find("dt")) {
        if (t->kind != Kind::kScalar || t->value.size() != 1 ||
            std::string_view("dfi").find(t->value[0]) == std::string_view::npos)
          fail(key, expected + " with dt d, f or i", describe(*t));
        dt = t->value[0];
      }
      data = n.find("data");
      if (!data) fail(key, expected, "a map without 'data'");
    }
    if (data->kind != Kind::kSequence) fail(key, expected, describe(n));
    if (static_cast<int>(data->items.size()) != rows * cols)
      fail(key, expected, "a list of " + std::to_string(data->items.size()) + " numbers");
    Eigen::MatrixXd out(rows, cols);
    for (int i = 0; i < rows * cols; ++i) {
      const auto v = number(data->items[static_cast<std::size_t>(i)]);
      if (!v) fail(key, expected, "a list with a non-number");
      double x = *v;
      if (dt == 'f') x = static_cast<float>(x);
      if (dt == 'i' && !integer(data->items[static_cast<std::size_t>(i)]))
        fail(key, expected + " of integers (dt i)", "a non-integer");
      if (!std::isfinite(x)) fail(key, expected + " of finite numbers", "a non-finite entry");
      out(i / cols, i % cols) = x + 0.0;  // -0 is 0: OpenCV writes both as "0."
    }
    return out;
  }

 private:
  // An unquoted number: what strtod reads whole, or YAML's .inf/.nan spellings.
  static std::optional<double> number(const detail::YamlNode& n) {
    if (n.kind != detail::YamlNode::Kind::kScalar || !n.plain || n.value.empty()) return std::nullopt;
    std::string_view v = n.value;
    const bool minus = v[0] == '-';
    std::string_view body = (v[0] == '-' || v[0] == '+') ? v.substr(1) : v;
    if (body == ".inf" || body == ".Inf" || body == ".INF")
      return minus ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    if (v == ".nan" || v == ".NaN" || v == ".NAN") return std::numeric_limits<double>::quiet_NaN();
    // Only the characters of a decimal number (strtod also takes "inf", "nan" and hex).
    if (v.find_first_not_of("0123456789+-.eE") != std::string_view::npos) return std::nullopt;
    char* end = nullptr;
    const std::string text(v);
    const double x = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size()) return std::nullopt;
    return x;
  }

  static std::optional<int> integer(const detail::YamlNode& n) {
    if (n.kind != detail::YamlNode::Kind::kScalar || !n.plain || n.value.empty()) return std::nullopt;
    if (n.value.find_first_not_of("0123456789+-") != std::string::npos) return std::nullopt;
    char* end = nullptr;
    errno = 0;
    const long x = std::strtol(n.value.c_str(), &end, 10);
    if (end != n.value.c_str() + n.value.size() || errno == ERANGE || x < std::numeric_limits<int>::min() ||
        x > std::numeric_limits<int>::max())
      return std::nullopt;
    return static_cast<int>(x);
  }

  static std::string describe(const detail::YamlNode& n) {
    using Kind = detail::YamlNode::Kind;
    if (n.kind == Kind::kSequence) return "a list of " + std::to_string(n.items.size()) + " items";
    if (n.kind == Kind::kMap) return "a map";
    if (n.value.empty()) return "an empty value";
    if (integer(n)) return "the integer " + n.value;
    if (number(n)) return "the number " + n.value;
    return "the string '" + n.value + "'";
  }

  std::filesystem::path file_;
  std::string text_;
  detail::YamlNode root_;
  std::size_t end_line_ = 1;
};

cv::Mat to_cv(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}

cv::FileStorage open_for_writing(const std::filesystem::path& file) {
  cv::FileStorage fs;
  try {
    fs.open(file.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw format_error(file, 1, 1, "a writable file", e.err);
  }
  if (!fs.isOpened()) throw format_error(file, 1, 1, "a writable file", "cannot open for writing");
  return fs;
}

}  // namespace

est::CameraModel read_camera_yaml(const std::filesystem::path& file) {
  const YamlFile y(file);
  est::CameraModel cam;
  cam.image_width = y.integer("image_width");
  cam.image_height = y.integer("image_height");
  if (cam.image_width <= 0) y.fail("image_width", "a positive integer", std::to_string(cam.image_width));
  if (cam.image_height <= 0) y.fail("image_height", "a positive integer", std::to_string(cam.image_height));
  cam.K = y.matrix("camera_matrix", 3, 3);
  if (!(cam.K(0, 0) > 0.0 && cam.K(1, 1) > 0.0) || std::abs(cam.K(2, 2) - 1.0) > 1e-9 || cam.K(1, 0) != 0.0 ||
      cam.K(2, 0) != 0.0 || cam.K(2, 1) != 0.0)
    y.fail("camera_matrix", "an upper-triangular intrinsic matrix [fx s cx; 0 fy cy; 0 0 1], fx, fy > 0",
           "another matrix");
  cam.dist = y.matrix("distortion_coefficients", 1, 5).transpose();
  cam.R_cw = y.matrix("R_cw", 3, 3);
  const double orth = (cam.R_cw * cam.R_cw.transpose() - Eigen::Matrix3d::Identity()).norm();
  if (orth > 1e-4 || cam.R_cw.determinant() < 0.0)
    y.fail("R_cw", "a rotation matrix (orthonormal within 1e-4, det +1)",
           "|R R^T - I| = " + std::to_string(orth) + ", det " + std::to_string(cam.R_cw.determinant()));
  // Hand-written files carry few digits: use the nearest exact rotation.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cam.R_cw, Eigen::ComputeFullU | Eigen::ComputeFullV);
  cam.R_cw = svd.matrixU() * svd.matrixV().transpose();
  cam.t_cw = y.matrix("t_cw", 3, 1);
  return cam;
}

void write_camera_yaml(const std::filesystem::path& file, const est::CameraModel& camera) {
  auto fs = open_for_writing(file);
  fs << "image_width" << camera.image_width;
  fs << "image_height" << camera.image_height;
  fs << "camera_matrix" << to_cv(camera.K);
  fs << "distortion_coefficients" << to_cv(camera.dist.transpose());
  fs << "R_cw" << to_cv(camera.R_cw);
  fs << "t_cw" << to_cv(camera.t_cw);
  fs.release();
}

est::Subject read_subject_yaml(const std::filesystem::path& file) {
  const YamlFile y(file);
  est::Subject s;
  s.upper_arm_length = y.real("upper_arm_length");
  s.forearm_length = y.real("forearm_length");
  if (!(s.upper_arm_length > 0.0 && s.upper_arm_length < 2.0))
    y.fail("upper_arm_length", "a length in metres in (0, 2)", std::to_string(s.upper_arm_length));
  if (!(s.forearm_length > 0.0 && s.forearm_length < 2.0))
    y.fail("forearm_length", "a length in metres in (0, 2)", std::to_string(s.forearm_length));
  s.p_shoulder_W = y.matrix("shoulder", 3, 1);
  const std::string seg = y.string("imu_segment");
  if (seg == "forearm") {
    s.imu_segment = est::ImuSegment::kForearm;
  } else if (seg == "upper_arm") {
    s.imu_segment = est::ImuSegment::kUpperArm;
  } else {
    y.fail("imu_segment", "'forearm' or 'upper_arm'", "'" + seg + "'");
  }
  if (y.has("side")) {
    const std::string side = y.string("side");
    if (side == "right") {
      s.side = est::Side::kRight;
    } else if (side == "left") {
      s.side = est::Side::kLeft;
    } else {
      y.fail("side", "'right' or 'left'", "'" + side + "'");
    }
  }
  if (y.has("forward")) {
    const Eigen::Vector3d f = y.matrix("forward", 3, 1);
    Eigen::Vector3d horizontal(f.x(), f.y(), 0.0);
    // The trunk frame is z up, y forward: the facing direction must have a horizontal part.
    if (horizontal.norm() < 1e-3)
      y.fail("forward", "a unit vector with a horizontal component", "a vertical or zero vector");
    if (std::abs(f.norm() - 1.0) > 0.01)
      y.fail("forward", "a unit vector", "norm " + std::to_string(f.norm()));
    s.forward_W = f.normalized();
  }
  return s;
}

void write_subject_yaml(const std::filesystem::path& file, const est::Subject& subject) {
  auto fs = open_for_writing(file);
  fs << "upper_arm_length" << subject.upper_arm_length;
  fs << "forearm_length" << subject.forearm_length;
  fs << "shoulder" << to_cv(subject.p_shoulder_W);
  fs << "imu_segment" << (subject.imu_segment == est::ImuSegment::kForearm ? "forearm" : "upper_arm");
  fs << "side" << (subject.side == est::Side::kRight ? "right" : "left");
  fs << "forward" << to_cv(subject.forward_W);
  fs.release();
}

}  // namespace armtrack::io
