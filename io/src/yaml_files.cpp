// camera.yaml and subject.yaml through cv::FileStorage, exactly the keys of issue 3. Errors name the
// line and column of the offending key (found in the raw text: FileStorage does not keep positions).
#include <armtrack/io/session_folder.hpp>

#include <Eigen/SVD>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "csv.hpp"

namespace armtrack::io {
namespace {

using detail::format_error;

// OpenCV writes parse errors as "... in function 'NAME(LINE): message'": the line (1 when there is
// none) and the message. In memory mode NAME is the text itself up to its first NUL (so a file can
// put "(0): " there): the marker is the last "(LINE): " with LINE > 0.
std::pair<std::size_t, std::string> parse_error(std::string_view what) {
  std::pair<std::size_t, std::string> found{1, std::string(what.substr(0, what.find('\n')))};
  for (std::size_t open = what.find('('); open != std::string_view::npos; open = what.find('(', open + 1)) {
    std::size_t i = open + 1;
    std::size_t line = 0;
    while (i < what.size() && i < open + 10 && std::isdigit(static_cast<unsigned char>(what[i])))
      line = line * 10 + static_cast<std::size_t>(what[i++] - '0');
    if (line > 0 && what.substr(i, 3) == "): ") {
      std::string_view msg = what.substr(i + 3);
      while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.remove_suffix(1);
      if (!msg.empty() && msg.back() == '\'') msg.remove_suffix(1);
      found = {line, std::string(msg)};
    }
  }
  return found;
}

bool blank_or_comment(std::string_view l) {
  const std::size_t i = l.find_first_not_of(" \t\r");
  return i == std::string_view::npos || l[i] == '#';
}

// Both files are one map of "key: value" lines, optionally after "%YAML:1.0" and "---" lines (what
// write_*_yaml writes). OpenCV 4.6's parser loops for ever on some texts of other shapes: a second
// document that does not start with "---" (after "...", or after a first document begun on the
// "---" line and ended by a less indented line). So the shape is checked on the raw text first, and
// a refusal names the line. Returns normally when the text has that shape.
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

/// The raw text and the parsed storage of one YAML file, for reading values with located errors.
class YamlFile {
 public:
  explicit YamlFile(std::filesystem::path file)
      : file_(std::move(file)), text_(detail::read_whole_file(file_)) {
    check_one_document(file_, text_);
    try {
      fs_.open(text_, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    } catch (const cv::Exception& e) {
      // OpenCV writes parse errors as "...(LINE): message"; keep the line when it is there.
      const auto [line, msg] = parse_error(e.what());
      throw format_error(file_, line, 1, "an OpenCV FileStorage YAML file", msg);
    } catch (const std::exception& e) {
      // OpenCV 4.6's parser lets a few standard exceptions out (std::length_error on some
      // malformed input): still a bad file, not a crash.
      throw format_error(file_, 1, 1, "an OpenCV FileStorage YAML file", e.what());
    }
    if (!fs_.isOpened())
      throw format_error(file_, 1, 1, "an OpenCV FileStorage YAML file", "unparsable text");
    // Keys are looked up in the top-level map: a list or a bare value there has none (and
    // FileNode::operator[] would throw on it).
    if (!fs_.root().isMap())
      throw format_error(file_, 1, 1, "an OpenCV FileStorage YAML file of 'key: value' lines",
                         describe(fs_.root()));
  }

  /// Line and column (1-based) of "key:" at the start of a line, or the end of the file when absent.
  std::pair<std::size_t, std::size_t> locate(std::string_view key) const {
    std::size_t line = 1;
    for (std::size_t pos = 0; pos < text_.size();) {
      const std::size_t nl = text_.find('\n', pos);
      const std::string_view l =
          std::string_view(text_).substr(pos, (nl == std::string::npos ? text_.size() : nl) - pos);
      if (l.rfind(key, 0) == 0 && l.size() > key.size() && l[key.size()] == ':') return {line, 1};
      if (nl == std::string::npos) break;
      pos = nl + 1;
      ++line;
    }
    return {line, 1};
  }

  [[noreturn]] void fail(std::string_view key, std::string_view expected, std::string_view got) const {
    const auto [line, col] = locate(key);
    throw format_error(file_, line, col, "'" + std::string(key) + "' as " + std::string(expected), got);
  }

  cv::FileNode node(std::string_view key, std::string_view expected) const {
    const cv::FileNode n = fs_[std::string(key)];
    if (n.empty()) fail(key, expected, "no such key");
    return n;
  }
  bool has(std::string_view key) const { return !fs_[std::string(key)].empty(); }

  double real(std::string_view key) const {
    const cv::FileNode n = node(key, "a number");
    if (!n.isReal() && !n.isInt()) fail(key, "a number", describe(n));
    return static_cast<double>(n);
  }

  int integer(std::string_view key) const {
    const cv::FileNode n = node(key, "an integer");
    if (!n.isInt()) fail(key, "an integer", describe(n));
    return static_cast<int>(n);
  }

  std::string string(std::string_view key) const {
    const cv::FileNode n = node(key, "a string");
    if (!n.isString()) fail(key, "a string", describe(n));
    return static_cast<std::string>(n);
  }

  /// A ROWSxCOLS matrix as cv::FileStorage writes it (!!opencv-matrix) or a plain list of numbers.
  Eigen::MatrixXd matrix(std::string_view key, int rows, int cols) const {
    const std::string expected = "a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix";
    const cv::FileNode n = node(key, expected);
    cv::Mat m;
    if (n.isMap()) {
      // Look at the declared size first: OpenCV allocates rows x cols before reading the data.
      const cv::FileNode nr = n["rows"], nc = n["cols"];
      if (!nr.isInt() || !nc.isInt() || static_cast<int>(nr) <= 0 || static_cast<int>(nc) <= 0 ||
          static_cast<long long>(static_cast<int>(nr)) * static_cast<int>(nc) !=
              static_cast<long long>(rows) * cols)
        fail(key, expected,
             nr.isInt() && nc.isInt()
                 ? std::to_string(static_cast<int>(nr)) + "x" + std::to_string(static_cast<int>(nc))
                 : "a map without integer 'rows' and 'cols'");
      try {
        n >> m;
      } catch (const cv::Exception& e) {
        fail(key, expected, e.err);
      } catch (const std::exception& e) {
        fail(key, expected, e.what());
      }
    } else if (n.isSeq()) {
      std::vector<double> v;
      for (const auto& e : n) {
        if (!e.isReal() && !e.isInt()) fail(key, expected, "a list with a non-number");
        v.push_back(static_cast<double>(e));
      }
      if (static_cast<int>(v.size()) == rows * cols) m = cv::Mat(v, true).reshape(1, rows);
    }
    if (m.empty() || m.channels() != 1) fail(key, expected, describe(n));
    // A 3x1 vector written as 1x3 (or the reverse) is the same thing: accept both.
    if (m.rows != rows || m.cols != cols) {
      if (m.total() == static_cast<std::size_t>(rows * cols) && (rows == 1 || cols == 1) &&
          (m.rows == 1 || m.cols == 1))
        m = m.reshape(1, rows);
      else
        fail(key, expected, std::to_string(m.rows) + "x" + std::to_string(m.cols));
    }
    cv::Mat d;
    m.convertTo(d, CV_64F);
    Eigen::MatrixXd out(rows, cols);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        out(r, c) = d.at<double>(r, c) + 0.0;  // -0 is 0: OpenCV writes both as "0."
        if (!std::isfinite(out(r, c))) fail(key, expected + " of finite numbers", "a non-finite entry");
      }
    return out;
  }

 private:
  static std::string describe(const cv::FileNode& n) {
    if (n.isString()) return "the string '" + static_cast<std::string>(n) + "'";
    if (n.isInt()) return "the integer " + std::to_string(static_cast<int>(n));
    if (n.isReal()) return "the number " + std::to_string(static_cast<double>(n));
    if (n.isSeq()) return "a list of " + std::to_string(n.size()) + " items";
    if (n.isMap()) return "a map";
    return "an empty value";
  }

  std::filesystem::path file_;
  std::string text_;
  cv::FileStorage fs_;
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
