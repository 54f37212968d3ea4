#pragma once
// JSON text at the edge of the engine: the one place where text a client or a
// file supplies becomes a JSON document and where a document becomes text.
// Invariant: nothing a client or a file supplies can make a dump throw. Every
// writer of JSON text that may hold foreign strings (error messages echoing
// input, ids, names) goes through DumpJson, whose invalid UTF-8 becomes
// U+FFFD instead of nlohmann's type_error.316; readers reject invalid UTF-8
// with an InputError that names the source and the byte offset.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "engine/core/utf8.h"

namespace skywatch {

// dump() that never throws on strings holding invalid UTF-8 (replaced by
// U+FFFD). indent < 0: compact, as nlohmann's default.
std::string DumpJson(const nlohmann::json& doc, int indent = -1);

// Parses `text`; on any error throws InputError "<source>: invalid JSON: ..."
// whose message is itself valid UTF-8 (invalid input is named by its offset,
// never echoed raw).
nlohmann::json ParseJson(std::string_view text, const std::string& source);

}  // namespace skywatch
