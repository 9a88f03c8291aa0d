#include "footfall/core/config.hpp"

#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include "footfall/core/error.hpp"

namespace footfall {
namespace {

std::string joinPath(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
}

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return fmt::format("'{}'", node.Scalar());
  if (node.IsSequence()) return "a list";
  return "a mapping";
}

// Reads a YAML tree onto a visited struct; every key of every mapping must be claimed by a
// field or section, so typos are caught.
class YamlReader final : public ConfigVisitor {
 public:
  YamlReader(YAML::Node root, std::string source) : source_(std::move(source)) {
    if (root.IsDefined() && !root.IsNull() && !root.IsMap())
      fail(ErrorCategory::Config, "{}: top level must be a mapping of sections, got {}", where(root), describe(root));
    stack_.push_back(Frame{root, "", {}});
  }

  void finish() {
    checkUnknown(stack_.back());
    stack_.pop_back();
  }

  void field(std::string_view key, bool& value, std::string_view) override {
    if (auto n = lookup(key)) {
      if (!n->IsScalar() || !YAML::convert<bool>::decode(*n, value)) typeError(key, *n, "true or false");
    }
  }
  void field(std::string_view key, int& value, std::string_view) override {
    if (auto n = lookup(key)) {
      if (!n->IsScalar() || !YAML::convert<int>::decode(*n, value)) typeError(key, *n, "an integer");
    }
  }
  void field(std::string_view key, double& value, std::string_view) override {
    if (auto n = lookup(key)) {
      if (!n->IsScalar() || !YAML::convert<double>::decode(*n, value)) typeError(key, *n, "a number");
    }
  }
  void field(std::string_view key, std::string& value, std::string_view) override {
    if (auto n = lookup(key)) {
      if (!n->IsScalar()) typeError(key, *n, "a string");
      value = n->Scalar();
    }
  }
  void field(std::string_view key, std::vector<double>& value, std::string_view) override {
    if (auto n = lookup(key)) {
      if (!n->IsSequence()) typeError(key, *n, "a list of numbers");
      std::vector<double> out;
      for (const auto& item : *n) {
        double v = 0;
        if (!item.IsScalar() || !YAML::convert<double>::decode(item, v)) typeError(key, item, "a list of numbers");
        out.push_back(v);
      }
      value = std::move(out);
    }
  }
  void choice(std::string_view key, std::string& value, std::initializer_list<std::string_view> choices,
              std::string_view help) override {
    const std::string before = value;
    field(key, value, help);
    for (auto c : choices)
      if (c == value) return;
    const std::string got = value;
    value = before;
    fail(ErrorCategory::Config, "{}: '{}' must be one of [{}], got '{}'", source_, joinPath(stack_.back().path, key),
         fmt::join(choices, ", "), got);
  }

 protected:
  void beginSection(std::string_view key, std::string_view) override {
    Frame& parent = stack_.back();
    YAML::Node child;
    if (auto n = lookup(key)) {
      if (!n->IsMap() && !n->IsNull()) typeError(key, *n, "a mapping");
      child = *n;
    }
    stack_.push_back(Frame{child, joinPath(parent.path, key), {}});
  }
  void endSection() override { finish(); }

 private:
  struct Frame {
    YAML::Node node;  // undefined when the section is absent from this source
    std::string path;
    std::set<std::string> claimed;
  };

  std::optional<YAML::Node> lookup(std::string_view key) {
    Frame& f = stack_.back();
    f.claimed.insert(std::string(key));
    if (!f.node.IsDefined() || !f.node.IsMap()) return std::nullopt;
    const YAML::Node& map = f.node;
    YAML::Node n = map[std::string(key)];
    if (!n.IsDefined()) return std::nullopt;
    return n;
  }

  std::string where(const YAML::Node& node) const {
    const YAML::Mark m = node.Mark();
    if (m.line >= 0 && !m.is_null()) return fmt::format("{}:{}", source_, m.line + 1);
    return source_;
  }

  [[noreturn]] void typeError(std::string_view key, const YAML::Node& node, std::string_view expected) const {
    fail(ErrorCategory::Config, "{}: '{}' must be {}, got {}", where(node), joinPath(stack_.back().path, key), expected,
         describe(node));
  }

  void checkUnknown(const Frame& f) const {
    if (!f.node.IsDefined() || !f.node.IsMap()) return;
    for (const auto& kv : f.node) {
      const std::string key = kv.first.Scalar();
      if (!f.claimed.count(key)) {
        fail(ErrorCategory::Config, "{}: unknown key '{}' (known keys here: {})", where(kv.first), joinPath(f.path, key),
             fmt::join(f.claimed, ", "));
      }
    }
  }

  std::string source_;
  std::vector<Frame> stack_;
};

void readNode(const YAML::Node& root, const std::string& source, const ConfigVisitFn& visit) {
  YamlReader reader(root, source);
  visit(reader);
  reader.finish();
}

YAML::Node parseYaml(std::string_view text, const std::string& source) {
  try {
    return YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    fail(ErrorCategory::Config, "{}:{}: malformed YAML: {}", source, e.mark.line + 1, e.msg);
  }
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string formatDouble(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  std::string s = fmt::format("{}", v);  // shortest representation that round-trips
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

// Writes "key: value  # help" lines with two-space indentation per section.
class YamlWriter final : public ConfigVisitor {
 public:
  std::string str() const { return out_.str(); }

  void field(std::string_view key, bool& v, std::string_view help) override { line(key, v ? "true" : "false", help); }
  void field(std::string_view key, int& v, std::string_view help) override { line(key, std::to_string(v), help); }
  void field(std::string_view key, double& v, std::string_view help) override { line(key, formatDouble(v), help); }
  void field(std::string_view key, std::string& v, std::string_view help) override { line(key, quote(v), help); }
  void field(std::string_view key, std::vector<double>& v, std::string_view help) override {
    std::vector<std::string> items;
    for (double d : v) items.push_back(formatDouble(d));
    line(key, fmt::format("[{}]", fmt::join(items, ", ")), help);
  }
  void choice(std::string_view key, std::string& v, std::initializer_list<std::string_view> choices,
              std::string_view help) override {
    line(key, quote(v), fmt::format("{} ({})", help, fmt::join(choices, " | ")));
  }

 protected:
  void beginSection(std::string_view key, std::string_view help) override {
    out_ << std::string(2 * depth_, ' ') << key << ":";
    if (!help.empty()) out_ << "  # " << help;
    out_ << "\n";
    ++depth_;
  }
  void endSection() override { --depth_; }

 private:
  void line(std::string_view key, const std::string& value, std::string_view help) {
    out_ << std::string(2 * depth_, ' ') << key << ": " << value;
    if (!help.empty()) out_ << "  # " << help;
    out_ << "\n";
  }
  std::ostringstream out_;
  int depth_ = 0;
};

}  // namespace

namespace detail {

void readConfigFile(const std::filesystem::path& file, const ConfigVisitFn& visit) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    fail(ErrorCategory::Input, "config file '{}' does not exist or is not a regular file", file.string());
  std::ifstream in(file);
  if (!in) fail(ErrorCategory::Io, "cannot open config file '{}'", file.string());
  std::stringstream buffer;
  buffer << in.rdbuf();
  readNode(parseYaml(buffer.str(), file.string()), file.string(), visit);
}

void readConfigString(std::string_view yaml, std::string_view source_name, const ConfigVisitFn& visit) {
  const std::string source(source_name);
  readNode(parseYaml(yaml, source), source, visit);
}

void applyConfigOverride(std::string_view assignment, const ConfigVisitFn& visit) {
  const std::string source = fmt::format("--set {}", assignment);
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0)
    fail(ErrorCategory::Config, "{}: expected section.key=value", source);
  const std::string path(assignment.substr(0, eq));
  const std::string value(assignment.substr(eq + 1));
  std::vector<std::string> keys;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    keys.push_back(path.substr(start, dot - start));
    if (keys.back().empty()) fail(ErrorCategory::Config, "{}: empty key in '{}'", source, path);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  YAML::Node leaf;
  try {
    leaf = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    fail(ErrorCategory::Config, "{}: value is not valid YAML: {}", source, e.msg);
  }
  YAML::Node root = leaf;
  for (auto it = keys.rbegin(); it != keys.rend(); ++it) {
    YAML::Node parent(YAML::NodeType::Map);
    parent[*it] = root;
    root = parent;
  }
  readNode(root, source, visit);
}

std::string writeConfigYaml(const ConfigVisitFn& visit) {
  YamlWriter writer;
  visit(writer);
  return writer.str();
}

}  // namespace detail
}  // namespace footfall
