#pragma once
// Strict reading of JSON configuration (the scenario file): every object's
// keys are checked against the ones the reader asked for, so an unknown or
// misspelt key is an error naming its JSON path, as are wrong types and
// non-finite numbers. Errors are InputError("<source>: <path>: <problem>").
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

namespace skywatch::io {

// Parses JSON text; a syntax error names the source, line:column and the
// JSON path reached (e.g. "s.json:12:18: uavs[0].path.speed_mps: invalid
// JSON: ..."), found by re-reading the text with a path-tracking SAX parser.
nlohmann::json ParseJsonWithPaths(const std::string& text, const std::string& source);

class StrictObject {
 public:
  // Throws if `value` is not an object.
  StrictObject(const nlohmann::json& value, std::string path, const std::string* source);
  // Throws on the first key that was never asked for (call when done).
  void Done() const;

  bool Has(const std::string& key) const;
  std::string ChildPath(const std::string& key) const;
  const nlohmann::json& Get(const std::string& key);  // required
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;

  double Number(const std::string& key);
  double Number(const std::string& key, double fallback);
  // Number with bounds (inclusive).
  double Number(const std::string& key, double fallback, double lo, double hi);
  double RequiredNumber(const std::string& key, double lo, double hi);
  int Int(const std::string& key, int fallback, int lo, int hi);
  bool Bool(const std::string& key, bool fallback);
  std::string String(const std::string& key);
  std::string String(const std::string& key, const std::string& fallback);
  std::vector<double> Numbers(const std::string& key, std::size_t min_n, std::size_t max_n);
  Eigen::Vector3d Vec3(const std::string& key);
  Eigen::Vector3d Vec3(const std::string& key, const Eigen::Vector3d& fallback);
  Eigen::Vector2d Vec2(const std::string& key, const Eigen::Vector2d& fallback);
  // An [r, g, b] colour with entries in [0, 255].
  Eigen::Vector3d Colour(const std::string& key, const Eigen::Vector3d& fallback);
  // A required object member, as a StrictObject.
  StrictObject Object(const std::string& key);
  // Array members: each element's path is "key[i]".
  const nlohmann::json& Array(const std::string& key);

  const std::string& path() const { return path_; }
  const std::string& source() const { return *source_; }

 private:
  const nlohmann::json* value_;
  std::string path_;
  const std::string* source_;
  mutable std::set<std::string> used_;
};

// "<source>: <path>: <what>".
[[noreturn]] void FailAt(const std::string& source, const std::string& path,
                         const std::string& what);
// Element path of an array member.
std::string IndexPath(const std::string& path, std::size_t i);
double NumberAt(const nlohmann::json& v, const std::string& path, const std::string& source);

}  // namespace skywatch::io
