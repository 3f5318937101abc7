#include "core/plan/led_colour.h"

#include <gtest/gtest.h>

namespace swan::plan {
namespace {

TEST(LedColourTest, ADarkColourIsBrightenedToTheFloorWithItsHueKept) {
  // A black coat's dark blue-grey (20, 24, 40) at a floor of 0.5: its largest channel goes to
  // 128 and the others keep their ratios to it.
  const Rgb c = LedColour({20, 24, 40}, LedColourMode::kTracked, 0.5);
  EXPECT_EQ(c[2], 128);
  EXPECT_EQ(c[0], 64);
  EXPECT_NEAR(c[1], 76.8, 0.5);
}

TEST(LedColourTest, BrightColoursAreUnchangedAndBlackBecomesGreyAtTheFloor) {
  EXPECT_EQ(LedColour({200, 10, 10}, LedColourMode::kTracked, 0.5), (Rgb{200, 10, 10}));
  EXPECT_EQ(LedColour({0, 0, 0}, LedColourMode::kTracked, 0.4), (Rgb{102, 102, 102}));
  // A floor of 0 keeps every colour, black included.
  EXPECT_EQ(LedColour({0, 0, 0}, LedColourMode::kTracked, 0.0), (Rgb{0, 0, 0}));
}

TEST(LedColourTest, TheReferenceMappingSendsLuminanceThroughPlasma) {
  // Luminance 0: plasma's deep blue end; 1: its yellow end; 0.5: its middle anchor.
  EXPECT_EQ(LedColour({0, 0, 0}, LedColourMode::kLuminancePlasma, 0.5), (Rgb{13, 8, 135}));
  EXPECT_EQ(LedColour({255, 255, 255}, LedColourMode::kLuminancePlasma, 0.5), (Rgb{240, 249, 33}));
  const Rgb mid = LedColour({128, 128, 128}, LedColourMode::kLuminancePlasma, 0.5);
  EXPECT_NEAR(mid[0], 204, 2);
  EXPECT_NEAR(mid[1], 71, 2);
  EXPECT_NEAR(mid[2], 120, 2);
}

}  // namespace
}  // namespace swan::plan
