#include "engine/io/json_text.h"

#include "engine/core/error.h"

namespace skywatch {

std::string DumpJson(const nlohmann::json& doc, int indent) {
  return doc.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json ParseJson(std::string_view text, const std::string& source) {
  RequireUtf8(text, source);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, out_of_range for 1e999
    throw InputError(SanitizeUtf8(source) + ": invalid JSON: " + SanitizeUtf8(e.what()));
  }
}

}  // namespace skywatch
