// The simulator's scenario reader (also the site config's JSON reader,
// engine/sim/strict_json): accept or InputError.
#include "engine/sim/scenario.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace skywatch;
  fuzz::ExpectOnlyInputErrors([&] { (void)sim::ScenarioFromJson(fuzz::Text(data, size), "fuzz"); });
  return 0;
}
