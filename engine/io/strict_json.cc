#include "engine/io/strict_json.h"

#include <cmath>

#include "engine/core/error.h"
#include "engine/io/json_text.h"

namespace skywatch::io {
namespace {

using nlohmann::json;

// Tracks the JSON path while the SAX parser walks the text, so that a syntax
// error can say where in the document it is.
class PathTracker : public nlohmann::json_sax<json> {
 public:
  struct Level {
    bool is_array;
    std::size_t index;
    std::string key;
  };
  std::vector<Level> stack;
  std::string error;
  std::size_t error_position = 0;

  std::string Path() const {
    std::string p;
    for (const Level& l : stack) {
      if (l.is_array) {
        p += "[" + std::to_string(l.index) + "]";
      } else if (!l.key.empty()) {
        p += (p.empty() ? "" : ".") + l.key;
      }
    }
    return p;
  }
  void Value() {
    if (!stack.empty() && stack.back().is_array) ++stack.back().index;
  }
  bool null() override { return Value(), true; }
  bool boolean(bool) override { return Value(), true; }
  bool number_integer(number_integer_t) override { return Value(), true; }
  bool number_unsigned(number_unsigned_t) override { return Value(), true; }
  bool number_float(number_float_t, const string_t&) override { return Value(), true; }
  bool string(string_t&) override { return Value(), true; }
  bool binary(binary_t&) override { return Value(), true; }
  bool start_object(std::size_t) override { return stack.push_back({false, 0, ""}), true; }
  bool key(string_t& k) override { return stack.back().key = k, true; }
  bool end_object() override {
    stack.pop_back();
    return Value(), true;
  }
  bool start_array(std::size_t) override { return stack.push_back({true, 0, ""}), true; }
  bool end_array() override {
    stack.pop_back();
    return Value(), true;
  }
  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception& ex) override {
    error = ex.what();
    error_position = position;
    return false;
  }
};

std::string TypeName(const json& v) { return v.type_name(); }

}  // namespace

void FailAt(const std::string& source, const std::string& path, const std::string& what) {
  throw InputError(source + ": " + (path.empty() ? std::string("(top level)") : path) + ": " +
                   what);
}

std::string IndexPath(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

double NumberAt(const json& v, const std::string& path, const std::string& source) {
  if (!v.is_number()) FailAt(source, path, "expected a number, found " + TypeName(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) FailAt(source, path, "expected a finite number");
  return d;
}

json ParseJsonWithPaths(const std::string& text, const std::string& source) {
  RequireUtf8(text, source);
  try {
    return json::parse(text);
  } catch (const json::exception&) {  // parse_error, or out_of_range for 1e999
  }
  PathTracker tracker;
  json::sax_parse(text, &tracker);
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i + 1 < tracker.error_position && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  const std::string path = tracker.Path();
  throw InputError(source + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                   (path.empty() ? std::string("(top level)") : path) + ": invalid JSON (" +
                   tracker.error + ")");
}

StrictObject::StrictObject(const json& value, std::string path, const std::string* source)
    : value_(&value), path_(std::move(path)), source_(source) {
  if (!value.is_object()) FailAt(*source_, path_, "expected an object, found " + TypeName(value));
}

void StrictObject::Done() const {
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    if (!used_.count(it.key())) FailAt(*source_, ChildPath(it.key()), "unknown key");
  }
}

bool StrictObject::Has(const std::string& key) const {
  used_.insert(key);
  return value_->contains(key);
}

std::string StrictObject::ChildPath(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void StrictObject::Fail(const std::string& key, const std::string& what) const {
  FailAt(*source_, key.empty() ? path_ : ChildPath(key), what);
}

const json& StrictObject::Get(const std::string& key) {
  if (!Has(key)) FailAt(*source_, path_, "missing required key '" + key + "'");
  return value_->at(key);
}

double StrictObject::Number(const std::string& key) {
  return NumberAt(Get(key), ChildPath(key), *source_);
}

double StrictObject::Number(const std::string& key, double fallback) {
  return Has(key) ? Number(key) : fallback;
}

double StrictObject::Number(const std::string& key, double fallback, double lo, double hi) {
  const double d = Number(key, fallback);
  if (!(d >= lo && d <= hi)) {
    Fail(key, "must be in [" + nlohmann::json(lo).dump() + ", " + nlohmann::json(hi).dump() + "]");
  }
  return d;
}

double StrictObject::RequiredNumber(const std::string& key, double lo, double hi) {
  Get(key);
  return Number(key, 0.0, lo, hi);
}

int StrictObject::Int(const std::string& key, int fallback, int lo, int hi) {
  if (!Has(key)) return fallback;
  const json& v = Get(key);
  if (!v.is_number_integer() && !v.is_number_unsigned()) Fail(key, "expected an integer");
  const long long i = v.get<long long>();
  if (i < lo || i > hi)
    Fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(i);
}

bool StrictObject::Bool(const std::string& key, bool fallback) {
  if (!Has(key)) return fallback;
  const json& v = Get(key);
  if (!v.is_boolean()) Fail(key, "expected true or false, found " + TypeName(v));
  return v.get<bool>();
}

std::string StrictObject::String(const std::string& key) {
  const json& v = Get(key);
  if (!v.is_string()) Fail(key, "expected a string, found " + TypeName(v));
  return v.get<std::string>();
}

std::string StrictObject::String(const std::string& key, const std::string& fallback) {
  return Has(key) ? String(key) : fallback;
}

std::vector<double> StrictObject::Numbers(const std::string& key, std::size_t min_n,
                                          std::size_t max_n) {
  const json& v = Get(key);
  if (!v.is_array()) Fail(key, "expected an array of numbers, found " + TypeName(v));
  if (v.size() < min_n || v.size() > max_n) {
    Fail(key, "expected " +
                  (min_n == max_n ? std::to_string(min_n)
                                  : std::to_string(min_n) + " to " + std::to_string(max_n)) +
                  " numbers, found " + std::to_string(v.size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i)
    out.push_back(NumberAt(v[i], IndexPath(ChildPath(key), i), *source_));
  return out;
}

Eigen::Vector3d StrictObject::Vec3(const std::string& key) {
  const auto n = Numbers(key, 3, 3);
  return {n[0], n[1], n[2]};
}

Eigen::Vector3d StrictObject::Vec3(const std::string& key, const Eigen::Vector3d& fallback) {
  return Has(key) ? Vec3(key) : fallback;
}

Eigen::Vector2d StrictObject::Vec2(const std::string& key, const Eigen::Vector2d& fallback) {
  if (!Has(key)) return fallback;
  const auto n = Numbers(key, 2, 2);
  return {n[0], n[1]};
}

Eigen::Vector3d StrictObject::Colour(const std::string& key, const Eigen::Vector3d& fallback) {
  if (!Has(key)) return fallback;
  const Eigen::Vector3d c = Vec3(key);
  for (int i = 0; i < 3; ++i) {
    if (!(c[i] >= 0 && c[i] <= 255))
      FailAt(*source_, IndexPath(ChildPath(key), i), "colour components must be in [0, 255]");
  }
  return c;
}

StrictObject StrictObject::Object(const std::string& key) {
  return StrictObject(Get(key), ChildPath(key), source_);
}

const json& StrictObject::Array(const std::string& key) {
  const json& v = Get(key);
  if (!v.is_array()) Fail(key, "expected an array, found " + TypeName(v));
  return v;
}

}  // namespace skywatch::io
