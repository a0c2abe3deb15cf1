#pragma once
// The one validating reader of pidloc's YAML configurations. Each module keeps a plain config
// struct with defaults; apps fill it from a ConfigSection, key by key, with the expected type
// and range. A key the program does not know, a value of the wrong type or out of range is a
// DataError naming the file, the line, the dotted key and what was expected.
//
//   ConfigFile file = ConfigFile::load("configs/run.yaml");
//   ConfigSection odometry = file.root().section("odometry");
//   config.voxel_size = odometry.number("voxel_size", config.voxel_size, 0.01, 10.0);
//   file.finish();  // throws on every key nobody asked for

#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace pidloc {

class ConfigSection;

class ConfigFile {
 public:
  static ConfigFile load(const std::filesystem::path& path);
  static ConfigFile parse(const std::string& text, const std::string& source);
  // An empty configuration: every value takes its default.
  static ConfigFile empty(const std::string& source = "<defaults>");

  ConfigSection root();
  // Throws a DataError listing the first key that was never read (a typo, or a key of another
  // program), so a misspelt option never passes silently.
  void finish() const;
  const std::string& source() const;

 private:
  struct State;
  std::shared_ptr<State> state_;
  friend class ConfigSection;
};

class ConfigSection {
 public:
  // Each returns the value under `key`, or `fallback` when the key is absent.
  double number(const std::string& key, double fallback, double min, double max);
  long long integer(const std::string& key, long long fallback, long long min, long long max);
  bool flag(const std::string& key, bool fallback);
  std::string text(const std::string& key, const std::string& fallback,
                   const std::vector<std::string>& allowed = {});
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback,
                              std::size_t size, double min, double max);
  // A nested mapping; an absent key gives an empty section whose reads all take defaults.
  ConfigSection section(const std::string& key);
  bool has(const std::string& key) const;

 private:
  ConfigSection(std::shared_ptr<ConfigFile::State> state, std::shared_ptr<YAML::Node> node,
                std::string prefix);
  std::string dotted(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& expected,
                         const std::string& found) const;
  std::shared_ptr<YAML::Node> child(const std::string& key) const;

  std::shared_ptr<ConfigFile::State> state_;
  std::shared_ptr<YAML::Node> node_;  // null for an absent section
  std::string prefix_;
  friend class ConfigFile;
};

}  // namespace pidloc
