#pragma once

// Typed access to the maps of a scenario section (flight:, follow: ...): every error is an
// InputError at the node's line of the file (yaml-cpp marks are 0-based, messages 1-based as in
// editors). Shared by the pipelines' scenario readers.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "mavis/base/errors.h"

namespace mavis::pipelines::internal {

class SectionReader {
 public:
  explicit SectionReader(std::filesystem::path path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& message) const {
    throw InputError(path_, node.Mark().line + 1, message);
  }
  void CheckMap(const YAML::Node& node, const std::string& what,
                const std::vector<std::string>& known) const {
    if (!node.IsMap()) Fail(node, fmt::format("'{}' must be a map", what));
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        Fail(kv.first,
             fmt::format("unknown key '{}' in {}; known: {}", key, what, fmt::join(known, ", ")));
      }
    }
  }
  double Double(const YAML::Node& map, const std::string& key, double fallback) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    double value = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, value) || !std::isfinite(value)) {
      Fail(n, fmt::format("'{}' must be a finite number", key));
    }
    return value;
  }
  double Positive(const YAML::Node& map, const std::string& key, double fallback) const {
    const double value = Double(map, key, fallback);
    if (!(value > 0.0)) Fail(map[key], fmt::format("'{}' must be > 0, got {}", key, value));
    return value;
  }
  double NonNegative(const YAML::Node& map, const std::string& key, double fallback) const {
    const double value = Double(map, key, fallback);
    if (!(value >= 0.0)) Fail(map[key], fmt::format("'{}' must be >= 0, got {}", key, value));
    return value;
  }
  int Int(const YAML::Node& map, const std::string& key, int fallback) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    int value = 0;
    if (!n.IsScalar() || !YAML::convert<int>::decode(n, value)) {
      Fail(n, fmt::format("'{}' must be a whole number", key));
    }
    return value;
  }
  bool Bool(const YAML::Node& map, const std::string& key, bool fallback) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    bool value = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, value)) {
      Fail(n, fmt::format("'{}' must be true or false", key));
    }
    return value;
  }
  std::string String(const YAML::Node& map, const std::string& key,
                     const std::string& fallback) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    if (!n.IsScalar()) Fail(n, fmt::format("'{}' must be a string", key));
    return n.as<std::string>();
  }
  // The sequence node itself (named key in messages) as `size` finite numbers.
  Eigen::VectorXd Vector(const YAML::Node& node, const std::string& key, int size) const {
    if (!node.IsSequence() || static_cast<int>(node.size()) != size) {
      Fail(node, fmt::format("'{}' must be a list of {} numbers", key, size));
    }
    Eigen::VectorXd v(size);
    for (int i = 0; i < size; ++i) {
      double x = 0.0;
      if (!node[i].IsScalar() || !YAML::convert<double>::decode(node[i], x) || !std::isfinite(x)) {
        Fail(node[i], fmt::format("'{}' must be a list of {} finite numbers", key, size));
      }
      v(i) = x;
    }
    return v;
  }
  Eigen::Vector2d Vector2(const YAML::Node& map, const std::string& key,
                          const Eigen::Vector2d& fallback) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    return Vector(n, key, 2);
  }
  // Runs f(); an InvalidOptions it throws (a Check() failing) becomes an InputError at node.
  template <typename F>
  void Checked(const YAML::Node& node, F&& f) const {
    try {
      f();
    } catch (const InvalidOptions& e) {
      Fail(node, e.what());
    }
  }

 private:
  std::filesystem::path path_;
};

}  // namespace mavis::pipelines::internal
