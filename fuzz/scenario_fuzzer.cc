// The simulator's scenario reader (on engine/io/strict_json, the strict JSON
// reader of every config): accept or InputError.
#include "engine/sim/scenario.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace skywatch;
  fuzz::ExpectOnlyInputErrors([&] { (void)sim::ScenarioFromJson(fuzz::Text(data, size), "fuzz"); });
  return 0;
}
