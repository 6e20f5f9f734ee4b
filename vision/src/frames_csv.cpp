#include <armtrack/vision/frames_csv.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>

namespace armtrack::vision {

namespace {

// Splits one CSV line and parses `n` leading numeric cells; extra columns are ignored.
std::vector<double> parse_row(const std::filesystem::path& file, int line_no, std::string_view line,
                              std::size_t n) {
  std::vector<double> cells;
  std::size_t pos = 0;
  for (std::size_t c = 0; c < n; ++c) {
    if (pos > line.size())
      throw VisionError(file.string() + ":" + std::to_string(line_no) + ":" +
                        std::to_string(line.size() + 1) + ": expected " + std::to_string(n) +
                        " columns, got " + std::to_string(c));
    const std::size_t end = std::min(line.find(',', pos), line.size());
    std::string_view cell = line.substr(pos, end - pos);
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.remove_suffix(1);
    double x = 0.0;
    const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), x);
    if (cell.empty() || r.ec != std::errc() || r.ptr != cell.data() + cell.size() || !std::isfinite(x)) {
      throw VisionError(file.string() + ":" + std::to_string(line_no) + ":" + std::to_string(pos + 1) +
                        ": expected a number in column " + std::to_string(c + 1) + ", got '" +
                        std::string(cell) + "'");
    }
    cells.push_back(x);
    pos = end + 1;
  }
  return cells;
}

// A frame number: a whole number in [0, INT_MAX] (a cast of anything else is undefined).
int frame_number(const std::filesystem::path& file, int line_no, double x) {
  if (!(x >= 0.0 && x <= static_cast<double>(std::numeric_limits<int>::max()) && x == std::floor(x)))
    throw VisionError(file.string() + ":" + std::to_string(line_no) +
                      ":1: expected a frame number (a whole number >= 0), got " + std::to_string(x));
  return static_cast<int>(x);
}

/// Shortest text that reads back as the same double.
std::string exact(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

template <typename Row, typename Make>
std::vector<Row> read_csv(const std::filesystem::path& file, std::string_view header, std::size_t n,
                          Make make) {
  std::ifstream in(file);
  if (!in) throw VisionError(file.string() + ": cannot open (missing or unreadable)");
  std::string line;
  if (!std::getline(in, line))
    throw VisionError(file.string() + ":1:1: expected header '" + std::string(header) +
                      "', got an empty file");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  // The leading columns must be exactly these (extra columns may follow).
  if (line.rfind(header, 0) != 0 || (line.size() > header.size() && line[header.size()] != ',')) {
    throw VisionError(file.string() + ":1:1: expected header '" + std::string(header) + "', got '" + line +
                      "'");
  }
  std::vector<Row> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    rows.push_back(make(parse_row(file, line_no, line, n), line_no));
  }
  return rows;
}

}  // namespace

std::vector<FrameTime> read_frames_csv(const std::filesystem::path& file) {
  double last_t = -1e300;
  return read_csv<FrameTime>(file, "frame,t", 2, [&](const std::vector<double>& c, int line_no) {
    if (c[1] <= last_t) {
      throw VisionError(file.string() + ":" + std::to_string(line_no) + ":1: expected t increasing, got " +
                        std::to_string(c[1]) + " after " + std::to_string(last_t));
    }
    last_t = c[1];
    return FrameTime{frame_number(file, line_no, c[0]), c[1]};
  });
}

void write_frames_csv(const std::filesystem::path& file, const std::vector<FrameTime>& rows) {
  std::FILE* f = std::fopen(file.string().c_str(), "w");
  if (!f) throw VisionError(file.string() + ": cannot open for writing");
  std::fprintf(f, "frame,t\n");
  // Times and points as exact as read (a rounded time could tie two frames, which the reader refuses).
  for (const auto& r : rows) std::fprintf(f, "%d,%s\n", r.frame, exact(r.t).c_str());
  std::fclose(f);
}

std::vector<ColourSample> read_colour_samples_csv(const std::filesystem::path& file) {
  return read_csv<ColourSample>(file, "frame,x,y", 3, [&](const std::vector<double>& c, int line_no) {
    return ColourSample{frame_number(file, line_no, c[0]), cv::Point2d(c[1], c[2])};
  });
}

void write_colour_samples_csv(const std::filesystem::path& file, const std::vector<ColourSample>& rows) {
  std::FILE* f = std::fopen(file.string().c_str(), "w");
  if (!f) throw VisionError(file.string() + ": cannot open for writing");
  std::fprintf(f, "frame,x,y\n");
  for (const auto& r : rows)
    std::fprintf(f, "%d,%s,%s\n", r.frame, exact(r.p_px.x).c_str(), exact(r.p_px.y).c_str());
  std::fclose(f);
}

}  // namespace armtrack::vision
