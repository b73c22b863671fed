#pragma once
// Read-only view of one plugin's (or any) node of the scenario YAML, with source locations.
// Every accessor that finds a missing key, a wrong type or an out-of-range value throws
// ConfigError naming file, line, column and the dotted key path. Keys a plugin never reads are
// reported by the host as unknown after configure() returns, so plugins need not list them.
#include <pntfuse/export.hpp>

#include <Eigen/Core>

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace pntfuse {

class PNTFUSE_SDK_API ConfigError : public std::runtime_error {
 public:
  // `where` is "file:line:col" (or "file" when no position is known); `key` the dotted path.
  ConfigError(std::string where, std::string key, const std::string& message);
  const std::string& where() const noexcept { return where_; }
  const std::string& key() const noexcept { return key_; }

 private:
  std::string where_;
  std::string key_;
};

class PNTFUSE_SDK_API ConfigNode {
 public:
  ~ConfigNode();
  ConfigNode(const ConfigNode&);
  ConfigNode& operator=(const ConfigNode&);

  bool has(const std::string& key) const;
  ConfigNode child(const std::string& key) const;  // required
  std::vector<std::string> keys() const;           // of a map node, in file order

  bool is_map() const;
  bool is_sequence() const;
  bool is_scalar() const;
  std::size_t size() const;                 // of a sequence
  ConfigNode element(std::size_t i) const;  // of a sequence

  // Required scalars; the two-argument forms return the default when the key is absent.
  double number(const std::string& key) const;
  double number(const std::string& key, double default_value) const;
  double positive(const std::string& key) const;  // > 0
  double positive(const std::string& key, double default_value) const;
  double non_negative(const std::string& key) const;  // >= 0
  double non_negative(const std::string& key, double default_value) const;
  long integer(const std::string& key) const;
  long integer(const std::string& key, long default_value) const;
  bool boolean(const std::string& key) const;
  bool boolean(const std::string& key, bool default_value) const;
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& default_value) const;

  // A scalar (broadcast to `size`) or a list of exactly `size` numbers.
  Eigen::VectorXd vector(const std::string& key, int size) const;
  // Same, every element >= 0 (sigmas) or > 0 (time constants, intervals).
  Eigen::VectorXd non_negative_vector(const std::string& key, int size) const;
  Eigen::VectorXd positive_vector(const std::string& key, int size) const;
  // A list of numbers of any length.
  std::vector<double> numbers(const std::string& key) const;

  // This node itself as a value.
  double as_number() const;
  std::string as_string() const;

  // A path-valued key, resolved relative to the directory of the scenario file.
  std::filesystem::path path(const std::string& key) const;

  std::string key_path() const;                       // dotted path of this node, e.g. "measurements[2]"
  std::string location() const;                       // "file:line:col" of this node
  std::string location(const std::string& key) const; // of a child key (this node's when absent)
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;

 private:
  struct Impl;
  friend struct ConfigNodeAccess;  // the host's side (not part of the SDK)
  explicit ConfigNode(std::shared_ptr<Impl> impl);

  std::shared_ptr<Impl> impl_;
};

// Parses YAML text (`file_name` is used in locations and to resolve relative paths), e.g. a
// plugin's node in a unit test. Syntax errors throw ConfigError with the parser's line and column.
// The candidate closest to `word` by edit distance when it is close enough to be a likely typo
// (at most max(2, |word|/3) edits), else "" — what every "did you mean" of pntfuse uses.
PNTFUSE_SDK_API std::string closest_word(const std::string& word, const std::vector<std::string>& candidates);

PNTFUSE_SDK_API ConfigNode parse_config(const std::string& yaml_text,
                                        const std::string& file_name = "<string>");

}  // namespace pntfuse
