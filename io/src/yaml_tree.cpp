#include "yaml_tree.hpp"

#include <yaml.h>

#include <memory>

#include "csv.hpp"

namespace armtrack::io::detail {

const YamlNode* YamlNode::find(std::string_view key) const {
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (keys[i] == key) return &values[i];
  return nullptr;
}

namespace {

constexpr int kMaxDepth = 8;

class Parser {
 public:
  Parser(const std::filesystem::path& file, std::string_view text) : file_(file), text_(text) {
    yaml_parser_initialize(&parser_);
    yaml_parser_set_input_string(&parser_, reinterpret_cast<const unsigned char*>(text_.data()),
                                 text_.size());
  }
  ~Parser() { yaml_parser_delete(&parser_); }
  Parser(const Parser&) = delete;
  Parser& operator=(const Parser&) = delete;

  YamlNode document() {
    next();
    expect(YAML_STREAM_START_EVENT, "the start of the text");
    next();
    if (event_.type == YAML_STREAM_END_EVENT)
      fail_here("one YAML map of 'key: value' lines", "an empty file");
    expect(YAML_DOCUMENT_START_EVENT, "a YAML document");
    next();
    if (event_.type != YAML_MAPPING_START_EVENT)
      fail_here("one YAML map of 'key: value' lines",
                event_.type == YAML_SEQUENCE_START_EVENT ? "a list" : "a value");
    YamlNode root = node(0);
    next();
    expect(YAML_DOCUMENT_END_EVENT, "the end of the document");
    next();
    if (event_.type != YAML_STREAM_END_EVENT) fail_here("one YAML document", "a second document");
    return root;
  }

 private:
  struct Event {
    yaml_event_t e;
    bool held = false;
    ~Event() { release(); }
    void release() {
      if (held) yaml_event_delete(&e);
      held = false;
    }
  };

  void next() {
    current_.release();
    if (!yaml_parser_parse(&parser_, &current_.e)) {
      const auto& m = parser_.problem_mark;
      std::string what = parser_.problem ? parser_.problem : "a YAML syntax error";
      if (parser_.context) what = std::string(parser_.context) + ": " + what;
      throw format_error(file_, m.line + 1, m.column + 1, "valid YAML", what);
    }
    current_.held = true;
    event_ = current_.e;
  }

  void expect(yaml_event_type_t type, std::string_view what) {
    if (event_.type != type) fail_here(what, describe(event_.type));
  }

  [[noreturn]] void fail_here(std::string_view expected, std::string_view got) const {
    throw format_error(file_, event_.start_mark.line + 1, event_.start_mark.column + 1, expected, got);
  }

  static const char* describe(yaml_event_type_t t) {
    switch (t) {
      case YAML_SCALAR_EVENT:
        return "a value";
      case YAML_SEQUENCE_START_EVENT:
        return "a list";
      case YAML_MAPPING_START_EVENT:
        return "a map";
      case YAML_ALIAS_EVENT:
        return "an alias ('*')";
      case YAML_DOCUMENT_START_EVENT:
        return "a second document";
      default:
        return "more text";
    }
  }

  // The node whose first event is event_ (a scalar, or the start of a list or map).
  YamlNode node(int depth) {
    YamlNode n;
    n.line = event_.start_mark.line + 1;
    n.column = event_.start_mark.column + 1;
    if (depth > kMaxDepth) fail_here("at most 8 levels of nesting", "deeper nesting");
    switch (event_.type) {
      case YAML_SCALAR_EVENT:
        n.kind = YamlNode::Kind::kScalar;
        n.value.assign(reinterpret_cast<const char*>(event_.data.scalar.value), event_.data.scalar.length);
        n.plain = event_.data.scalar.style == YAML_PLAIN_SCALAR_STYLE;
        return n;
      case YAML_SEQUENCE_START_EVENT:
        n.kind = YamlNode::Kind::kSequence;
        for (next(); event_.type != YAML_SEQUENCE_END_EVENT; next()) n.items.push_back(node(depth + 1));
        return n;
      case YAML_MAPPING_START_EVENT:
        n.kind = YamlNode::Kind::kMap;
        for (next(); event_.type != YAML_MAPPING_END_EVENT; next()) {
          if (event_.type != YAML_SCALAR_EVENT) fail_here("a key", describe(event_.type));
          std::string key(reinterpret_cast<const char*>(event_.data.scalar.value), event_.data.scalar.length);
          const std::size_t key_line = event_.start_mark.line + 1;
          if (n.find(key)) fail_here("each key once", "'" + key + "' again");
          next();
          n.keys.push_back(std::move(key));
          n.values.push_back(node(depth + 1));
          n.key_lines.push_back(key_line);
        }
        return n;
      default:
        fail_here("a value, a list or a map", describe(event_.type));
    }
  }

  const std::filesystem::path& file_;
  std::string_view text_;
  yaml_parser_t parser_{};
  Event current_;
  yaml_event_t event_{};
};

}  // namespace

YamlNode parse_yaml(const std::filesystem::path& file, std::string_view text) {
  // OpenCV writes (and its readers expect) "%YAML:1.0" where YAML has "%YAML 1.0"; libyaml knows
  // 1.1 and 1.2 only, and 1.0 is read the same way here. The line stays, as a comment, so that line
  // numbers hold.
  std::string copy(text);
  if (copy.rfind("%YAML", 0) == 0) {
    const std::size_t eol = std::min(copy.find('\n'), copy.size());
    const std::string_view version = std::string_view(copy).substr(5, eol - 5);
    const std::size_t v = version.find_first_not_of(": \t");
    if (v == std::string_view::npos || version.substr(v, 2) != "1.")
      throw format_error(file, 1, 1, "'%YAML:1.0' or no directive",
                         "Unsupported YAML version '" + std::string(version.substr(0, 20)) + "'");
    copy[0] = '#';
  }
  return Parser(file, copy).document();
}

}  // namespace armtrack::io::detail
