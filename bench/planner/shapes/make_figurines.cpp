// make_figurines: writes the procedural figurines of a range of seeds (issue 25) as OFF files in
// millimetres, one line each with its parameters.
//   make_figurines [--first-seed N] [--count K] [--voxel-mm V] [--png] -o DIR
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>

#include "bench/planner/shapes/figurine.h"
#include "planner/errors.h"
#include "planner/io/mesh_writer.h"
#include "planner/render/ray_cast_renderer.h"

int main(int argc, char** argv) {
  CLI::App app{"make_figurines: procedural figurines (bodies, bent limbs, horns, tails) as OFF"};
  std::uint64_t first_seed = 1;
  int count = 20;
  double voxel_mm = 0.8;
  std::string out_dir;
  app.add_option("--first-seed", first_seed, "seed of the first figurine")->capture_default_str();
  app.add_option("--count", count, "figurines")->check(CLI::Range(1, 10000))->capture_default_str();
  app.add_option("--voxel-mm", voxel_mm, "meshing voxel, mm")
      ->check(CLI::Range(0.2, 4.0))
      ->capture_default_str();
  bool png = false;
  app.add_option("-o", out_dir, "output folder (created)")->required();
  app.add_flag("--png", png, "also draw each figurine from two sides (figurine-SEED.png)");
  CLI11_PARSE(app, argc, argv);
  std::filesystem::create_directories(out_dir);
  for (int i = 0; i < count; ++i) {
    const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(i);
    const flexcast::shapes::FigurineParams params = flexcast::shapes::random_figurine(seed);
    const flexcast::IndexedMesh mesh = flexcast::shapes::make_figurine(params, voxel_mm);
    const std::filesystem::path path =
        std::filesystem::path(out_dir) / ("figurine-" + std::to_string(seed) + ".off");
    try {
      flexcast::write_mesh(mesh, path);
      if (png) {
        const std::vector<flexcast::Rgb> grey(mesh.triangles.size(), flexcast::Rgb{200, 190, 170});
        flexcast::RenderOptions views;
        views.view_width_px = views.view_height_px = 320;
        flexcast::write_png(flexcast::render_face_colours(mesh, grey, views),
                            std::filesystem::path(path).replace_extension(".png"));
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "make_figurines: %s\n", e.what());
      return 1;
    }
    std::printf("%s  %zu faces  %s\n", path.filename().c_str(), mesh.triangles.size(),
                flexcast::shapes::describe(params).c_str());
  }
  return 0;
}
