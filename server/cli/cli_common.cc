#include "server/cli/cli_common.h"

#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>

#include "engine/core/error.h"

namespace skywatch::cli {

int NotImplemented(const std::string& command, const std::string& where) {
  std::cerr << "skywatch " << command << ": not implemented yet (" << where << ")\n";
  return kExitBadInput;
}

std::map<std::string, std::string> ParseIdPairs(const std::vector<std::string>& values,
                                                const std::string& flag) {
  std::map<std::string, std::string> out;
  for (const auto& v : values) {
    const auto eq = v.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == v.size()) {
      throw InputError(flag + " " + v + ": expected ID=FILE");
    }
    if (!out.emplace(v.substr(0, eq), v.substr(eq + 1)).second) {
      throw InputError(flag + " " + v + ": camera id '" + v.substr(0, eq) + "' given twice");
    }
  }
  return out;
}

std::vector<double> ParseNumberList(const std::string& text, const std::string& flag) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double value = 0;
    try {
      value = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(value))
      throw InputError(flag + ": '" + item + "' is not a finite number");
    out.push_back(value);
  }
  if (out.empty() || text.back() == ',') throw InputError(flag + ": expected numbers A,B,...");
  return out;
}

ModalityChoices ParseModalities(const std::vector<std::string>& values,
                                const std::set<std::string>& cameras, const std::string& flag) {
  std::optional<ModalityChoice> all;
  ModalityChoices one;
  for (const std::string& v : values) {
    const auto eq = v.find('=');
    const std::string id = eq == std::string::npos ? std::string() : v.substr(0, eq);
    const std::string name = eq == std::string::npos ? v : v.substr(eq + 1);
    ModalityChoice choice;
    if (!ParseModalityChoice(name, &choice))
      throw InputError(flag + " " + v + ": '" + name +
                       "' is not auto, visible, thermal or mono-visible");
    if (eq == std::string::npos) {
      if (all) throw InputError(flag + " " + v + ": a modality for every camera given twice");
      all = choice;
      continue;
    }
    if (!cameras.count(id)) throw InputError(flag + " " + v + ": no camera '" + id + "'");
    if (!one.emplace(id, choice).second)
      throw InputError(flag + " " + v + ": camera id '" + id + "' given twice");
  }
  if (all)
    for (const std::string& id : cameras) one.emplace(id, *all);  // ID=... kept
  return one;
}

}  // namespace skywatch::cli
