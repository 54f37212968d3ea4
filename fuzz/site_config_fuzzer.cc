// Site config reader (serve --config): accept or InputError, nothing else.
#include "fuzz/fuzz_input.h"
#include "server/app/site_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace skywatch;
  fuzz::ExpectOnlyInputErrors(
      [&] { (void)server::ParseSiteConfig(fuzz::Text(data, size), "fuzz.json", "/nonexistent"); });
  return 0;
}
