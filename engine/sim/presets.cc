// The presets are data files, engine/sim/presets/<name>.json, embedded at
// build time (preset_files.h). Shared parts live in sub-folders (e.g.
// presets/lens/) and are spliced in by "@include" (docs/simulator.md
// "Presets"): an object member "@include": "<part>" is replaced, where it
// stands, by the members of presets/<part>.json. PresetJson is the resolved
// text, so `--print-preset` prints exactly what PresetScenario parses.
#include "engine/sim/presets.h"

#include <map>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/sim/preset_files.h"

namespace skywatch::sim {
namespace {

using OrderedJson = nlohmann::ordered_json;
constexpr const char* kInclude = "@include";
constexpr int kMaxIncludeDepth = 8;

bool IsPart(const std::string& name) { return name.find('/') != std::string::npos; }

const PresetFile* FindFile(const std::string& name) {
  for (const PresetFile& f : PresetFiles())
    if (f.name == name) return &f;
  return nullptr;
}

OrderedJson Resolve(const OrderedJson& value, const std::string& file, int depth);

// The members of part `name`, themselves resolved.
OrderedJson IncludedPart(const OrderedJson& name, const std::string& file, int depth) {
  if (!name.is_string())
    throw InputError("preset file " + file + ": \"" + kInclude + "\" needs a part name");
  const std::string part = name.get<std::string>();
  const PresetFile* f = IsPart(part) ? FindFile(part) : nullptr;
  if (!f) throw InputError("preset file " + file + ": no part '" + part + "' to include");
  if (depth >= kMaxIncludeDepth)
    throw InputError("preset file " + file + ": includes nested too deep (a cycle?)");
  OrderedJson members = Resolve(OrderedJson::parse(f->text), part, depth + 1);
  if (!members.is_object())
    throw InputError("preset file " + part + ": a part must be a JSON object");
  return members;
}

OrderedJson Resolve(const OrderedJson& value, const std::string& file, int depth) {
  if (value.is_array()) {
    OrderedJson out = OrderedJson::array();
    for (const OrderedJson& v : value) out.push_back(Resolve(v, file, depth));
    return out;
  }
  if (!value.is_object()) return value;
  OrderedJson out = OrderedJson::object();
  auto add = [&](const std::string& key, OrderedJson v) {
    if (out.contains(key))
      throw InputError("preset file " + file + ": key '" + key + "' given twice (by an include)");
    out[key] = std::move(v);
  };
  for (const auto& [key, v] : value.items()) {
    if (key != kInclude) {
      add(key, Resolve(v, file, depth));
      continue;
    }
    const OrderedJson part = IncludedPart(v, file, depth);
    for (const auto& [k, m] : part.items()) add(k, m);
  }
  return out;
}

// name -> resolved scenario text, in PresetNames() order.
const std::map<std::string, std::string>& Texts() {
  static const auto* texts = [] {
    auto* m = new std::map<std::string, std::string>;
    for (const PresetFile& f : PresetFiles()) {
      if (IsPart(f.name)) continue;
      (*m)[f.name] = Resolve(OrderedJson::parse(f.text), f.name, 0).dump(2) + "\n";
    }
    return m;
  }();
  return *texts;
}

}  // namespace

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const PresetFile& f : PresetFiles())
    if (!IsPart(f.name)) names.push_back(f.name);
  return names;
}

const std::string& PresetJson(const std::string& name) {
  const auto& texts = Texts();
  const auto it = texts.find(name);
  if (it == texts.end()) {
    std::string known;
    for (const std::string& n : PresetNames()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("unknown preset '" + name + "' (known: " + known + ")");
  }
  return it->second;
}

std::string PresetDescription(const std::string& name) { return PresetScenario(name).description; }

Scenario PresetScenario(const std::string& name) {
  return ScenarioFromJson(PresetJson(name), "preset " + name);
}

}  // namespace skywatch::sim
