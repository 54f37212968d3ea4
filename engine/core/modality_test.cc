#include "engine/core/modality.h"

#include <gtest/gtest.h>

namespace skywatch {
namespace {

// The names: engine/classification/classifier_test.cc (Modality.NamesParseStrictly).
TEST(ModalityPrecedence, GivenBeatsTheRigCameraWhichBeatsAuto) {
  using C = ModalityChoice;
  EXPECT_EQ(ChooseModality(std::nullopt, C::kAuto), C::kAuto);
  EXPECT_EQ(ChooseModality(std::nullopt, C::kMonoVisible), C::kMonoVisible);
  EXPECT_EQ(ChooseModality(C::kThermal, C::kMonoVisible), C::kThermal);
  EXPECT_EQ(ChooseModality(C::kAuto, C::kMonoVisible), C::kAuto);
  const ModalityChoices given{{"cam2", C::kVisible}};
  EXPECT_EQ(ChooseModality(given, "cam1", C::kMonoVisible), C::kMonoVisible);
  EXPECT_EQ(ChooseModality(given, "cam2", C::kMonoVisible), C::kVisible);
}

}  // namespace
}  // namespace skywatch
