#pragma once
// docs/openapi.yaml for the server tests: the YAML subset it is written in,
// a JSON-schema subset validator, and a real response checked against the
// documented operation (tests/server/openapi_test.cc,
// tests/server/calibration_api_test.cc).
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace skywatch::server::testing {

using nlohmann::json;

// ---- the YAML subset docs/openapi.yaml is written in ---------------------------
// Block mappings and sequences by indentation, quoted or plain one-line
// scalars, flow lists of words ([a, b]), '#' comments. Anything else throws.
class MiniYaml {
 public:
  static json Parse(const std::string& text) {
    MiniYaml y;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      const auto first = line.find_first_not_of(' ');
      if (first == std::string::npos || line[first] == '#') continue;
      if (line.find('\t') != std::string::npos) throw std::runtime_error("tab in YAML: " + line);
      y.lines_.push_back({static_cast<int>(first), line.substr(first)});
    }
    std::size_t i = 0;
    json root = y.Block(i, 0);
    if (i != y.lines_.size()) throw std::runtime_error("YAML: unparsed line " + y.lines_[i].text);
    return root;
  }

 private:
  struct Line {
    int indent;
    std::string text;
  };

  static json Scalar(std::string s) {
    while (!s.empty() && s.back() == ' ') s.pop_back();
    if (s.empty()) return nullptr;
    if (s[0] == '"') {
      std::string out;
      std::size_t i = 1;
      for (; i < s.size() && s[i] != '"'; ++i) {
        if (s[i] == '\\' && i + 1 < s.size()) ++i;
        out.push_back(s[i]);
      }
      if (i >= s.size()) throw std::runtime_error("YAML: unterminated string " + s);
      return out;
    }
    if (s[0] == '\'') return s.substr(1, s.rfind('\'') - 1);
    if (s[0] == '[') {
      json list = json::array();
      std::stringstream items(s.substr(1, s.rfind(']') - 1));
      for (std::string item; std::getline(items, item, ',');) {
        const auto b = item.find_first_not_of(' ');
        if (b != std::string::npos) list.push_back(Scalar(item.substr(b)));
      }
      return list;
    }
    const auto comment = s.find(" #");
    if (comment != std::string::npos) s = s.substr(0, comment);
    while (!s.empty() && s.back() == ' ') s.pop_back();
    if (s == "true") return true;
    if (s == "false") return false;
    char* end = nullptr;
    const double number = std::strtod(s.c_str(), &end);
    if (end == s.c_str() + s.size() && s.find_first_of("0123456789") == 0) {
      return s.find('.') == std::string::npos ? json(static_cast<long>(number)) : json(number);
    }
    return s;
  }

  // "key: value" -> key, rest; throws if not a mapping line.
  static std::pair<std::string, std::string> KeyValue(const std::string& text) {
    std::string key;
    std::size_t colon;
    if (text[0] == '"') {
      const auto close = text.find('"', 1);
      key = text.substr(1, close - 1);
      colon = close + 1;
    } else {
      colon = text.find(": ");
      if (colon == std::string::npos && text.back() == ':') colon = text.size() - 1;
      if (colon == std::string::npos) throw std::runtime_error("YAML: expected key: " + text);
      key = text.substr(0, colon);
    }
    if (colon >= text.size() || text[colon] != ':') throw std::runtime_error("YAML: " + text);
    std::string rest = colon + 1 < text.size() ? text.substr(colon + 1) : "";
    const auto b = rest.find_first_not_of(' ');
    return {key, b == std::string::npos ? "" : rest.substr(b)};
  }

  static bool IsItem(const std::string& text) { return text == "-" || text.rfind("- ", 0) == 0; }

  json Block(std::size_t& i, int indent) {
    if (i < lines_.size() && IsItem(lines_[i].text)) return Sequence(i, indent);
    json map = json::object();
    while (i < lines_.size() && lines_[i].indent == indent && !IsItem(lines_[i].text)) {
      const auto [key, value] = KeyValue(lines_[i].text);
      ++i;
      if (!value.empty()) {
        map[key] = Scalar(value);
      } else if (i < lines_.size() && lines_[i].indent > indent) {
        map[key] = Block(i, lines_[i].indent);
      } else if (i < lines_.size() && lines_[i].indent == indent && IsItem(lines_[i].text)) {
        map[key] = Sequence(i, indent);
      } else {
        map[key] = nullptr;
      }
    }
    if (i < lines_.size() && lines_[i].indent > indent) {
      throw std::runtime_error("YAML: bad indentation at " + lines_[i].text);
    }
    return map;
  }

  json Sequence(std::size_t& i, int indent) {
    json list = json::array();
    while (i < lines_.size() && lines_[i].indent == indent && IsItem(lines_[i].text)) {
      const std::string rest = lines_[i].text.size() > 2 ? lines_[i].text.substr(2) : "";
      if (rest.empty()) {
        ++i;
        list.push_back(Block(i, lines_[i].indent));
      } else if (rest[0] != '"' && rest[0] != '[' &&
                 (rest.find(": ") != std::string::npos || rest.back() == ':')) {
        lines_[i] = {indent + 2, rest};  // "- key: v" opens a mapping at indent + 2
        list.push_back(Block(i, indent + 2));
      } else {
        list.push_back(Scalar(rest));
        ++i;
      }
    }
    return list;
  }

  std::vector<Line> lines_;
};

// ---- a JSON-schema subset: type, required, properties, items, enum, $ref -----
class Validator {
 public:
  explicit Validator(const json& spec) : spec_(spec) {}

  const json& Resolve(const json& node) const {
    if (!node.contains("$ref")) return node;
    std::string ref = node["$ref"];  // "#/components/schemas/X"
    const json* target = &spec_;
    std::stringstream parts(ref.substr(2));
    for (std::string part; std::getline(parts, part, '/');) target = &target->at(part);
    return Resolve(*target);
  }

  void Check(const json& schema_in, const json& value, const std::string& where,
             std::vector<std::string>* errors) const {
    const json& schema = Resolve(schema_in);
    // `nullable` on the schema or beside its $ref.
    if (value.is_null() && (schema.value("nullable", false) || schema_in.value("nullable", false)))
      return;
    const std::string type = schema.value("type", "");
    const auto fail = [&](const std::string& what) { errors->push_back(where + ": " + what); };
    if (type == "object" && !value.is_object()) return fail("expected an object");
    if (type == "array" && !value.is_array()) return fail("expected an array");
    if (type == "string" && !value.is_string()) return fail("expected a string");
    if (type == "number" && !value.is_number()) return fail("expected a number");
    if (type == "integer" && !value.is_number_integer()) return fail("expected an integer");
    if (type == "boolean" && !value.is_boolean()) return fail("expected a boolean");
    if (schema.contains("oneOf")) {  // exactly one alternative fits
      int fits = 0;
      for (const auto& alternative : schema["oneOf"]) {
        std::vector<std::string> sub;
        Check(alternative, value, where, &sub);
        fits += sub.empty() ? 1 : 0;
      }
      if (fits != 1) fail("fits " + std::to_string(fits) + " of the oneOf alternatives, not 1");
    }
    if (schema.contains("enum")) {
      bool found = false;
      for (const auto& e : schema["enum"]) found = found || e == value;
      if (!found) fail("not one of " + schema["enum"].dump() + ": " + value.dump());
    }
    if (schema.contains("minItems") && value.is_array() &&
        value.size() < schema["minItems"].get<std::size_t>()) {
      fail("too few items");
    }
    if (schema.contains("maxItems") && value.is_array() &&
        value.size() > schema["maxItems"].get<std::size_t>()) {
      fail("too many items");
    }
    if (value.is_object() && schema.contains("required")) {
      for (const auto& key : schema["required"]) {
        if (!value.contains(key.get<std::string>())) fail("missing required " + key.dump());
      }
    }
    if (value.is_object() && schema.contains("properties")) {
      const json& properties = schema["properties"];
      for (auto it = properties.begin(); it != properties.end(); ++it) {
        if (value.contains(it.key()))
          Check(it.value(), value[it.key()], where + "." + it.key(), errors);
      }
    }
    if (value.is_array() && schema.contains("items")) {
      for (std::size_t k = 0; k < value.size(); ++k) {
        Check(schema["items"], value[k], where + "[" + std::to_string(k) + "]", errors);
      }
    }
  }

 private:
  const json& spec_;
};

// docs/openapi.yaml (or another document in the same subset) parsed.
inline json LoadOpenApi(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return MiniYaml::Parse(text.str());
}

// Calls fn(path, method, operation) for every documented operation whose
// path starts with `prefix` (lower-case method, as in the document).
template <typename Fn>
void ForEachOperation(const json& spec, const std::string& prefix, Fn fn) {
  for (auto p = spec["paths"].begin(); p != spec["paths"].end(); ++p) {
    if (p.key().rfind(prefix, 0) != 0) continue;
    for (auto m = p.value().begin(); m != p.value().end(); ++m) fn(p.key(), m.key(), m.value());
  }
}

// The document's path template for a concrete path under /api/v1
// ("/calibration/layouts/3" -> "/calibration/layouts/{id}"); the query is
// ignored. Empty if none fits.
inline std::string DocPath(const json& spec, const std::string& target) {
  const auto split = [](const std::string& path) {
    std::vector<std::string> parts;
    std::stringstream in(path.substr(0, path.find('?')));
    for (std::string part; std::getline(in, part, '/');) parts.push_back(part);
    return parts;
  };
  const std::vector<std::string> want = split(target);
  for (auto it = spec["paths"].begin(); it != spec["paths"].end(); ++it) {
    const std::vector<std::string> have = split(it.key());
    if (have.size() != want.size()) continue;
    bool fits = true;
    for (std::size_t i = 0; i < have.size() && fits; ++i)
      fits = have[i] == want[i] || (!have[i].empty() && have[i].front() == '{');
    if (fits) return it.key();
  }
  return "";
}

// A real answer against the documented operation (`doc_path` as in the
// document, e.g. "/calibration/layouts/{id}"): its status must be
// documented, and a JSON body must fit the schema. The problems found, empty
// if none.
inline std::vector<std::string> CheckResponse(const json& spec, const Validator& validator,
                                              const std::string& method,
                                              const std::string& doc_path, int status,
                                              const std::string& content_type,
                                              const std::string& body) {
  const std::string what = method + " " + doc_path + " " + std::to_string(status);
  if (!spec["paths"].contains(doc_path) || !spec["paths"][doc_path].contains(method))
    return {what + ": operation not documented"};
  const json& op = spec["paths"][doc_path][method];
  if (!op["responses"].contains(std::to_string(status))) return {what + ": status not documented"};
  const json& response = validator.Resolve(op["responses"][std::to_string(status)]);
  if (!response.contains("content")) return {};
  const json& contents = response["content"];
  const std::string media = contents.begin().key();
  if (content_type.rfind(media, 0) != 0) return {what + ": content type " + content_type};
  if (media != "application/json") return {};
  json value;
  try {
    value = json::parse(body);
  } catch (const json::exception&) {
    return {what + ": body is not JSON"};
  }
  std::vector<std::string> errors;
  validator.Check(contents.begin().value()["schema"], value, what, &errors);
  return errors;
}

}  // namespace skywatch::server::testing
