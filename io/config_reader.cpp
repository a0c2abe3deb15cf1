#include "pidloc/io/config_reader.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <map>

#include "pidloc/io/data_error.h"
#include "pidloc/io/text.h"

namespace pidloc {

struct ConfigFile::State {
  std::string source;
  std::shared_ptr<YAML::Node> root;
  std::set<std::string> read_keys;  // dotted keys asked for, sections included
};

namespace {
std::string lineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? lineName(std::size_t(mark.line) + 1) + ", " : "";
}

std::string shown(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

// Every dotted key under `node`, leaves and sections alike.
void collectKeys(const YAML::Node& node, const std::string& prefix,
                 std::vector<std::pair<std::string, YAML::Node>>* keys) {
  if (!node.IsMap()) return;
  for (const auto& item : node) {
    const std::string key =
        prefix.empty() ? item.first.Scalar() : prefix + "." + item.first.Scalar();
    keys->emplace_back(key, item.first);
    collectKeys(item.second, key, keys);
  }
}
}  // namespace

ConfigFile ConfigFile::parse(const std::string& text, const std::string& source) {
  ConfigFile file;
  file.state_ = std::make_shared<State>();
  file.state_->source = source;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw DataError(source, e.mark.line >= 0 ? lineName(std::size_t(e.mark.line) + 1) : "",
                    "valid YAML", e.msg);
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap())
    throw DataError(source, "", "a YAML mapping of keys at the top level", shown(root));
  // yaml-cpp keeps both entries of a key given twice and a lookup finds the first: refused, so
  // that the value a user reads last is never silently ignored.
  std::vector<std::pair<std::string, YAML::Node>> keys;
  collectKeys(root, "", &keys);
  std::map<std::string, YAML::Node> first;
  for (const auto& [key, node] : keys) {
    const auto [earlier, inserted] = first.emplace(key, node);
    if (!inserted) {
      const YAML::Mark at = earlier->second.Mark();
      throw DataError(source, lineOf(node) + "key '" + key + "'", "each key once",
                      "'" + key + "' again" +
                          (at.line >= 0 ? " (first on " + lineName(std::size_t(at.line) + 1) + ")"
                                        : std::string()));
    }
  }
  file.state_->root = std::make_shared<YAML::Node>(root);
  return file;
}

ConfigFile ConfigFile::load(const std::filesystem::path& path) {
  return parse(readTextFile(path), path.string());
}

ConfigFile ConfigFile::empty(const std::string& source) {
  return parse("", source);
}

const std::string& ConfigFile::source() const {
  return state_->source;
}

ConfigSection ConfigFile::root() {
  return ConfigSection(state_, state_->root, "");
}

void ConfigFile::finish() const {
  std::vector<std::pair<std::string, YAML::Node>> keys;
  collectKeys(*state_->root, "", &keys);
  for (const auto& [key, node] : keys) {
    if (!state_->read_keys.count(key)) {
      throw DataError(state_->source, lineOf(node) + "key '" + key + "'",
                      "only keys this program knows", "an unknown key '" + key + "'");
    }
  }
}

ConfigSection::ConfigSection(std::shared_ptr<ConfigFile::State> state,
                             std::shared_ptr<YAML::Node> node, std::string prefix)
    : state_(std::move(state)), node_(std::move(node)), prefix_(std::move(prefix)) {}

std::string ConfigSection::dotted(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

bool ConfigSection::has(const std::string& key) const {
  return node_ && node_->IsMap() && (*node_)[key].IsDefined();
}

std::shared_ptr<YAML::Node> ConfigSection::child(const std::string& key) const {
  state_->read_keys.insert(dotted(key));
  if (!has(key)) return nullptr;
  return std::make_shared<YAML::Node>((*node_)[key]);
}

void ConfigSection::fail(const std::string& key, const std::string& expected,
                         const std::string& found) const {
  const std::shared_ptr<YAML::Node> value =
      has(key) ? std::make_shared<YAML::Node>((*node_)[key]) : nullptr;
  throw DataError(state_->source, (value ? lineOf(*value) : "") + "key '" + dotted(key) + "'",
                  expected, found);
}

double ConfigSection::number(const std::string& key, double fallback, double min, double max) {
  const auto value = child(key);
  if (!value) return fallback;
  const std::string expected = fmt::format("a number in [{}, {}]", min, max);
  if (!value->IsScalar()) fail(key, expected, shown(*value));
  double v = 0;
  try {
    v = parseDouble(trim(value->Scalar()), state_->source, dotted(key));
  } catch (const DataError&) {
    fail(key, expected, shown(*value));
  }
  if (!(v >= min && v <= max)) fail(key, expected, shown(*value));
  return v;
}

long long ConfigSection::integer(const std::string& key, long long fallback, long long min,
                                 long long max) {
  const auto value = child(key);
  if (!value) return fallback;
  const std::string expected = fmt::format("an integer in [{}, {}]", min, max);
  if (!value->IsScalar()) fail(key, expected, shown(*value));
  long long v = 0;
  try {
    v = parseInteger(trim(value->Scalar()), state_->source, dotted(key));
  } catch (const DataError&) {
    fail(key, expected, shown(*value));
  }
  if (v < min || v > max) fail(key, expected, shown(*value));
  return v;
}

bool ConfigSection::flag(const std::string& key, bool fallback) {
  const auto value = child(key);
  if (!value) return fallback;
  if (value->IsScalar()) {
    const std::string& s = value->Scalar();
    if (s == "true" || s == "True" || s == "yes") return true;
    if (s == "false" || s == "False" || s == "no") return false;
  }
  fail(key, "true or false", shown(*value));
}

std::string ConfigSection::text(const std::string& key, const std::string& fallback,
                                const std::vector<std::string>& allowed) {
  const auto value = child(key);
  if (!value) return fallback;
  std::string expected = "a string";
  if (!allowed.empty()) {
    expected = "one of";
    for (const std::string& a : allowed) expected += " '" + a + "'";
  }
  if (!value->IsScalar()) fail(key, expected, shown(*value));
  const std::string s = value->Scalar();
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
    fail(key, expected, shown(*value));
  }
  return s;
}

std::vector<double> ConfigSection::numbers(const std::string& key,
                                           const std::vector<double>& fallback, std::size_t size,
                                           double min, double max) {
  const auto value = child(key);
  if (!value) return fallback;
  const std::string expected = fmt::format("a list of {} numbers in [{}, {}]", size, min, max);
  if (!value->IsSequence() || value->size() != size) fail(key, expected, shown(*value));
  std::vector<double> out;
  for (const YAML::Node& item : *value) {
    double v = 0;
    try {
      if (!item.IsScalar()) throw DataError("", "", "");
      v = parseDouble(trim(item.Scalar()), state_->source, dotted(key));
    } catch (const DataError&) {
      fail(key, expected, shown(item));
    }
    if (!(v >= min && v <= max)) fail(key, expected, shown(item));
    out.push_back(v);
  }
  return out;
}

ConfigSection ConfigSection::section(const std::string& key) {
  const auto value = child(key);
  if (value && !value->IsMap()) fail(key, "a mapping of keys", shown(*value));
  return ConfigSection(state_, value, dotted(key));
}

}  // namespace pidloc
