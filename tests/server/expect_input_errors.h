#pragma once
// Table-driven refusal checks of the strict config readers: each input must
// be an InputError whose message contains the expected text.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "engine/core/error.h"

namespace skywatch::testing {

// `parse(input)` for every {input, expected} case.
template <typename Parse>
void ExpectInputErrors(Parse&& parse,
                       const std::vector<std::pair<std::string, std::string>>& cases) {
  for (const auto& [input, expected] : cases) {
    try {
      parse(input);
      ADD_FAILURE() << "accepted: " << input;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
          << "expected '" << expected << "' in: " << e.what();
    }
  }
}

}  // namespace skywatch::testing
