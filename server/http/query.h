#pragma once
// Small parsers of request text shared by the API's route handlers.
#include <cstdint>
#include <optional>
#include <string>

namespace skywatch::server {

// A non-negative decimal id of at most 18 digits; nullopt otherwise.
std::optional<std::int64_t> ParseId(const std::string& text);

}  // namespace skywatch::server
