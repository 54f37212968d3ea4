// rig.json reader: accept or InputError; an accepted rig writes back to a
// text that reads again to the same cameras.
#include "engine/io/rig_io.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace skywatch;
  fuzz::ExpectOnlyInputErrors([&] {
    const Rig rig = ParseRig(fuzz::Text(data, size), "fuzz.json");
    const Rig again = ParseRig(RigToJson(rig), "written rig");
    if (again.cameras.size() != rig.cameras.size()) std::abort();
    for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
      if (again.cameras[i].id != rig.cameras[i].id) std::abort();
    }
  });
  return 0;
}
