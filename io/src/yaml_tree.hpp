#pragma once
// A small tree of one YAML document, built from libyaml's event parser (Debian's libyaml, the
// reference C implementation, fuzzed by OSS-Fuzz). camera.yaml and subject.yaml are read through it
// rather than through cv::FileStorage, whose 4.6 parser loops for ever on some malformed texts (our
// fuzz targets found several). Every node keeps its line and column for the error messages.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace armtrack::io::detail {

struct YamlNode {
  enum class Kind { kScalar, kSequence, kMap } kind = Kind::kScalar;
  std::string value;                   ///< a scalar's text
  bool plain = true;                   ///< a scalar written without quotes (so it may be a number)
  std::vector<YamlNode> items;         ///< a sequence's items
  std::vector<std::string> keys;       ///< a map's keys, in order, unique
  std::vector<YamlNode> values;        ///< a map's values, one per key
  std::vector<std::size_t> key_lines;  ///< the line of each key (1-based)
  std::size_t line = 1, column = 1;    ///< where the node starts (1-based)

  /// The value of `key` in a map, or nullptr.
  const YamlNode* find(std::string_view key) const;
};

/// Parses `text` (one document whose root is a map) into a tree. OpenCV's "%YAML:1.0" first line is
/// taken as the YAML directive it stands for. Refuses aliases, a second document, keys given twice,
/// non-scalar keys and nesting deeper than 8, each with FormatError at its line and column.
YamlNode parse_yaml(const std::filesystem::path& file, std::string_view text);

}  // namespace armtrack::io::detail
