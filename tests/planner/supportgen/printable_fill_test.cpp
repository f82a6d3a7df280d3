// The fill that lets the cradle's shell print without support material: every solid voxel
// rests on the layer below (itself or a 4-neighbour, 45°), flat spans get an inverted pyramid
// rather than full columns, and what already prints gets nothing.

#include "planner/supportgen/printable_fill.h"

#include <gtest/gtest.h>

namespace flexcast {
namespace {

// Solid voxels above layer 0 that rest on nothing: not on (i, j, k-1) nor beside it.
std::size_t unsupported(const VoxelBlock& b) {
  std::size_t n = 0;
  for (int k = 1; k < b.nz; ++k)
    for (int j = 0; j < b.ny; ++j)
      for (int i = 0; i < b.nx; ++i)
        if (b.at(i, j, k) && !b.at(i, j, k - 1) && !b.at(i - 1, j, k - 1) &&
            !b.at(i + 1, j, k - 1) && !b.at(i, j - 1, k - 1) && !b.at(i, j + 1, k - 1))
          ++n;
  return n;
}

// 2 × 2 squares with three or four solid voxels over four empty ones (a flat overhang once
// contoured).
std::size_t flat_overhangs(const VoxelBlock& b) {
  std::size_t n = 0;
  for (int k = 1; k < b.nz; ++k)
    for (int j = 0; j + 1 < b.ny; ++j)
      for (int i = 0; i + 1 < b.nx; ++i) {
        int top = 0;
        bool bottom = false;
        for (int dj = 0; dj < 2; ++dj)
          for (int di = 0; di < 2; ++di)
            top += b.at(i + di, j + dj, k), bottom = bottom || b.at(i + di, j + dj, k - 1);
        n += top >= 3 && !bottom;
      }
  return n;
}

std::size_t count(const VoxelBlock& b, int k) {
  std::size_t n = 0;
  for (int j = 0; j < b.ny; ++j)
    for (int i = 0; i < b.nx; ++i) n += b.at(i, j, k);
  return n;
}

TEST(SupportPrintableFill, AFloatingFlatSpanGetsAnInvertedPyramidDownToTheBed) {
  VoxelBlock b(30, 30, 12);
  for (int j = 5; j < 25; ++j)
    for (int i = 5; i < 25; ++i) b.solid[b.index(i, j, 11)] = 1;
  const std::size_t added = add_printable_fill_in_place(b);
  EXPECT_EQ(unsupported(b), 0u);
  EXPECT_EQ(flat_overhangs(b), 0u);
  // One voxel in from every side per layer; the span's 4 corners, which no 4-neighbour of the
  // smaller square carries, get a column each.
  EXPECT_EQ(count(b, 10), 18u * 18u + 4);
  EXPECT_GT(count(b, 0), 0u) << "the pyramid stands on the bed";
  EXPECT_LT(added, 20u * 20u * 11u / 3) << "far less than full columns under the span";
}

TEST(SupportPrintableFill, WhatAlreadyPrintsGetsNothing) {
  VoxelBlock b(20, 6, 10);
  // A 45° ramp one voxel thick, on the bed, and a straight wall.
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 6; ++j) {
      b.solid[b.index(k, j, k)] = 1;
      b.solid[b.index(15, j, k)] = 1;
    }
  EXPECT_EQ(add_printable_fill_in_place(b), 0u);
}

TEST(SupportPrintableFill, ThinShelvesAndFlatSquaresAreCarried) {
  VoxelBlock b(12, 12, 8);
  // A one-voxel line in the air (erosion leaves nothing of it) and a 2 × 2 square on a ring.
  for (int i = 1; i < 11; ++i) b.solid[b.index(i, 1, 7)] = 1;
  for (int k = 0; k < 4; ++k)
    for (int j = 4; j < 10; ++j)
      for (int i = 4; i < 10; ++i)
        if (i == 4 || i == 9 || j == 4 || j == 9) b.solid[b.index(i, j, k)] = 1;
  for (int j = 5; j < 9; ++j)
    for (int i = 5; i < 9; ++i) b.solid[b.index(i, j, 4)] = 1;
  EXPECT_GT(add_printable_fill_in_place(b), 0u);
  EXPECT_EQ(unsupported(b), 0u);
  EXPECT_EQ(flat_overhangs(b), 0u);
}

TEST(SupportPrintableFill, RejectsAnEmptyBlock) {
  EXPECT_THROW(VoxelBlock(0, 3, 3), std::invalid_argument);
}

}  // namespace
}  // namespace flexcast
