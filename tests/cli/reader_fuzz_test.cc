// Fuzz-ish robustness of the readers: truncations and byte mutations of valid
// files either parse or raise InputError, never anything else (no crash, no
// std::exception of another kind, no abort).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "engine/core/error.h"
#include "engine/io/csv_io.h"
#include "engine/io/rig_io.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

const std::string kRig = R"({"version": 1, "cameras": [
 {"id": "cam1", "model": "kannala_brandt", "width": 1024, "height": 1024, "fov_deg": 160,
  "intrinsics": {"fx": 330.1, "fy": 330.2, "cx": 511.5, "cy": 511.5, "k": [0.01, -0.002, 0.0003, 0.0], "k2nd": 0.001},
  "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}},
 {"id": "cam2", "model": "pinhole_radtan", "width": 1920, "height": 1080,
  "intrinsics": {"fx": 1400, "fy": 1400, "cx": 960, "cy": 540, "dist": [-0.1, 0.01, 0.001, 0.0, 0.0]},
  "pose": {"R_wc": [0,-1,0, 1,0,0, 0,0,1], "t_wc": [12.5,-3,0.4]}}]})";

const std::string kObs =
    "frame,t,camera,x,y,w,h,score\n0,0.000000,cam1,340.0897,53.3883,4,4,0.9\n0,0.000000,cam2,1000."
    "5,20.25,3,3,0.8\n"
    "1,0.040000,cam1,341.0,54.0,4,4,0.9\n";

std::string Mutate(const std::string& s, std::mt19937& rng) {
  std::string m = s;
  std::uniform_int_distribution<int> kind(0, 4);
  std::uniform_int_distribution<std::size_t> pos(0, s.size() - 1);
  const char* junk[] = {"NaN",  "1e999",  "-", "\"", ",",
                        "}",    "]",      "{", "\n", "99999999999999999999",
                        "null", "\\u0000"};
  std::uniform_int_distribution<int> j(0, 11);
  switch (kind(rng)) {
    case 0:
      m.resize(pos(rng));  // truncate
      break;
    case 1:
      m[pos(rng)] = static_cast<char>(rng() & 0xff);  // random byte
      break;
    case 2:
      m.insert(pos(rng), junk[j(rng)]);
      break;
    case 3:
      m.erase(pos(rng), 1 + rng() % 8);
      break;
    default: {
      // replace a number-looking character run with junk
      const std::size_t p = m.find_first_of("0123456789", pos(rng));
      if (p != std::string::npos) m.replace(p, 1, junk[j(rng)]);
    }
  }
  return m;
}

TEST(ReaderFuzz, RigParserOnlyRaisesInputError) {
  std::mt19937 rng(42);
  int rejected = 0;
  for (int i = 0; i < 3000; ++i) {
    const std::string text = Mutate(kRig, rng);
    try {
      ParseRig(text, "fuzz.json");
    } catch (const InputError& e) {
      ++rejected;
      EXPECT_EQ(std::string(e.what()).rfind("fuzz.json: ", 0), 0u) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "non-InputError exception: " << e.what() << "\ninput:\n" << text;
    }
  }
  EXPECT_GT(rejected, 1000);  // most mutations break the file and are reported
}

TEST(ReaderFuzz, ObservationReaderOnlyRaisesInputError) {
  const Rig rig = ParseRig(kRig, "rig.json");
  const std::string dir = testing::MakeTempDir("skywatch_fuzz");
  const std::string path = dir + "/obs.csv";
  std::mt19937 rng(7);
  int rejected = 0;
  for (int i = 0; i < 2000; ++i) {
    { std::ofstream(path) << Mutate(kObs, rng); }
    try {
      ReadObservations(path, &rig);
    } catch (const InputError& e) {
      ++rejected;
      EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "non-InputError exception: " << e.what();
    }
  }
  EXPECT_GT(rejected, 500);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace skywatch
