#include "planner/render/ray_cast_renderer.h"

#include <gtest/gtest.h>
#include <png.h>

#include <cstdio>
#include <filesystem>

#include "planner/errors.h"
#include "tests/helpers/scratch_dir.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast {
namespace {

TEST(RenderRayCast, FacesShowTheirColoursAndBackgroundStaysWhite) {
  const IndexedMesh cube = testing::make_cube(10.0);
  std::vector<Rgb> colours(cube.triangles.size(), Rgb{200, 0, 0});
  RenderOptions options;
  options.view_width_px = options.view_height_px = 64;
  options.view_directions = {{0, 0, -1}};
  options.up = {0, 1, 0};
  const RgbImage image = render_face_colours(cube, colours, options);
  ASSERT_EQ(image.width_px, 64);
  const std::uint8_t* centre = &image.rgb[(32 * 64 + 32) * 3];
  EXPECT_GT(centre[0], 100);
  EXPECT_EQ(centre[1], 0);
  const std::uint8_t* corner = &image.rgb[0];
  EXPECT_EQ(corner[0], 255);
  EXPECT_EQ(corner[1], 255);
  // Looking down -z at the top face: its two triangles are the only ones hit in the middle.
  colours[2] = colours[3] = Rgb{0, 0, 200};
  const RgbImage top = render_face_colours(cube, colours, options);
  EXPECT_GT(top.rgb[(32 * 64 + 32) * 3 + 2], 100);
  EXPECT_THROW(render_face_colours(cube, {}, options), UsageError);
}

TEST(RenderRayCast, WritesAReadablePng) {
  const IndexedMesh sphere = testing::make_icosphere(1.0, 2);
  const RgbImage image =
      render_face_colours(sphere, std::vector<Rgb>(sphere.triangles.size(), Rgb{0, 128, 0}));
  const testing::ScratchDir dir;
  const std::filesystem::path path = dir / "render.png";
  write_png(image, path);
  FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  unsigned char signature[8];
  ASSERT_EQ(std::fread(signature, 1, 8, f), 8u);
  std::fclose(f);
  EXPECT_EQ(png_sig_cmp(signature, 0, 8), 0);
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
}

TEST(RenderRayCast, HeatMapRunsFromBlueToRedAndMarksTheLimit) {
  const Rgb low = stretch_colour(1.0, 1.2), high = stretch_colour(1.2, 1.2),
            over = stretch_colour(1.3, 1.2);
  EXPECT_GT(low[2], low[0]);
  EXPECT_GT(high[0], high[2]);
  EXPECT_EQ(over, (Rgb{220, 0, 220}));
}

}  // namespace
}  // namespace flexcast
