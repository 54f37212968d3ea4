#pragma once
// UTF-8 well-formedness (RFC 3629): the check every reader of foreign text
// applies at the edge (CSV rows, JSON documents, HTTP paths and queries), so
// that no ill-formed byte reaches a JSON dump, a log line or a client.
#include <string>
#include <string_view>

namespace skywatch {

// Offset of the first byte that is not part of well-formed UTF-8 (no
// overlong forms, no surrogates, nothing above U+10FFFF), or npos.
std::size_t FirstInvalidUtf8(std::string_view text);
inline bool IsValidUtf8(std::string_view text) {
  return FirstInvalidUtf8(text) == std::string_view::npos;
}

// `text` with every ill-formed byte replaced by U+FFFD: safe to print, log or
// put into a JSON string.
std::string SanitizeUtf8(std::string_view text);

// Throws InputError "<what>: not valid UTF-8 (byte N)" when `text` is not.
void RequireUtf8(std::string_view text, const std::string& what);

}  // namespace skywatch
