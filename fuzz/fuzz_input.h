#pragma once
// What every fuzz target shares: the input as text, and the rule that bad
// input may only ever raise InputError.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

#include "engine/core/error.h"

namespace skywatch::fuzz {

inline std::string Text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Runs `f`; InputError is the documented answer to bad input, anything else
// escaping is a finding (abort so that libFuzzer saves the input).
template <typename F>
void ExpectOnlyInputErrors(F&& f) {
  try {
    f();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::cerr << "not an InputError: " << e.what() << "\n";
    std::abort();
  }
}

}  // namespace skywatch::fuzz
