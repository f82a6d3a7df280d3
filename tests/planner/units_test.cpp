// Unit inference and scaling of input meshes.

#include "planner/units.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "planner/errors.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

TEST(Units, InfersTheUnitThatMakesTheObjectCastable) {
  EXPECT_EQ(infer_length_unit(0.12), LengthUnit::kMetre);
  EXPECT_EQ(infer_length_unit(12.0), LengthUnit::kCentimetre);
  EXPECT_EQ(infer_length_unit(120.0), LengthUnit::kMillimetre);
  EXPECT_EQ(infer_length_unit(0.156), LengthUnit::kMetre);  // the bunny
}

TEST(Units, ConversionScalesAndSaysWhatItInferred) {
  IndexedMesh cube = testing::make_cube(0.1);
  const UnitConversion c = convert_to_mm_in_place(cube, LengthUnit::kAuto, 0);
  EXPECT_TRUE(c.inferred);
  EXPECT_EQ(c.unit, LengthUnit::kMetre);
  EXPECT_THAT(c.note, ::testing::HasSubstr("inferred m"));
  EXPECT_DOUBLE_EQ(bounding_box(cube).size().maxCoeff(), 100.0);
}

TEST(Units, SizeOptionScalesTheLargestDimension) {
  IndexedMesh torus = testing::make_torus(3, 1, 16, 8);  // 8 units across
  convert_to_mm_in_place(torus, LengthUnit::kMetre, 120.0);
  EXPECT_NEAR(bounding_box(torus).size().maxCoeff(), 120.0, 1e-9);
}

TEST(Units, DeclaredUnitsWinOverInference) {
  IndexedMesh cube = testing::make_cube(0.1);
  const UnitConversion c = convert_to_mm_in_place(cube, LengthUnit::kAuto, 0, "mm");
  EXPECT_EQ(c.unit, LengthUnit::kMillimetre);
  EXPECT_THROW(parse_length_unit("inch"), UsageError);
}

}  // namespace
}  // namespace flexcast
