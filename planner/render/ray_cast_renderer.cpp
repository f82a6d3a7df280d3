#include "planner/render/ray_cast_renderer.h"

#include <embree3/rtcore.h>
#include <png.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "planner/errors.h"

namespace flexcast {
namespace {

// Owns the Embree device and scene of one mesh.
class EmbreeScene {
 public:
  explicit EmbreeScene(const IndexedMesh& mesh) {
    device_ = rtcNewDevice(nullptr);
    if (!device_) throw SolverFailed("Embree could not create a device for rendering");
    scene_ = rtcNewScene(device_);
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.positions.size()));
    for (std::size_t i = 0; i < mesh.positions.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(mesh.positions[i][k]);
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0,
                                                             RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                             mesh.triangles.size()));
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
      for (int k = 0; k < 3; ++k) t[3 * f + k] = mesh.triangles[f][k];
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene_, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene_);
  }
  ~EmbreeScene() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Face hit by the ray, the geometric normal and the distance there, or -1.
  std::int64_t hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                   Eigen::Vector3d& normal, float& depth) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = static_cast<float>(origin.x());
    rh.ray.org_y = static_cast<float>(origin.y());
    rh.ray.org_z = static_cast<float>(origin.z());
    rh.ray.dir_x = static_cast<float>(dir.x());
    rh.ray.dir_y = static_cast<float>(dir.y());
    rh.ray.dir_z = static_cast<float>(dir.z());
    rh.ray.tnear = 0;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.flags = 0;
    rh.ray.time = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return -1;
    normal = Eigen::Vector3d(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    depth = rh.ray.tfar * static_cast<float>(dir.norm());
    return rh.hit.primID;
  }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

// The frame of one view: the mesh's bounding sphere, scaled by the margin, fills the height.
ViewCamera frame_view(const BoundingBox& box, const RenderOptions& options, int view) {
  ViewCamera c;
  c.centre = 0.5 * (box.min + box.max);
  const double radius = std::max(0.5 * box.size().norm(), 1e-9);
  c.half_height_mm = radius * options.margin;
  c.eye_distance_mm = 2 * radius;
  c.aspect = static_cast<double>(options.view_width_px) / options.view_height_px;
  c.width_px = options.view_width_px;
  c.height_px = options.view_height_px;
  c.x_offset_px = view * options.view_width_px;
  c.dir = options.view_directions[view].normalized();
  c.up = options.up - options.up.dot(c.dir) * c.dir;
  if (c.up.norm() < 1e-9) c.up = c.dir.unitOrthogonal();
  c.up.normalize();
  c.right = c.dir.cross(c.up).normalized();
  return c;
}

void cast_view(const EmbreeScene& scene, const ViewCamera& c, const std::vector<Rgb>& face_colour,
               RenderedViews& out) {
  const Eigen::Vector3d light = (c.dir - 0.4 * c.up + 0.3 * c.right).normalized();
  const int image_width = out.image.width_px;
  tbb::parallel_for(0, c.height_px, [&](int row) {
    for (int col = 0; col < c.width_px; ++col) {
      const double x = ((col + 0.5) / c.width_px * 2 - 1) * c.half_height_mm * c.aspect;
      const double y = (1 - (row + 0.5) / c.height_px * 2) * c.half_height_mm;
      const Eigen::Vector3d origin = c.centre - c.eye_distance_mm * c.dir + x * c.right + y * c.up;
      Eigen::Vector3d normal;
      float depth = 0;
      const std::int64_t f = scene.hit(origin, c.dir, normal, depth);
      if (f < 0) continue;
      const double lambert = normal.norm() > 0 ? std::abs(normal.normalized().dot(light)) : 1.0;
      const double shade = 0.3 + 0.7 * lambert;
      const std::size_t pixel = static_cast<std::size_t>(row) * image_width + c.x_offset_px + col;
      out.depth_mm[pixel] = depth;
      std::uint8_t* px = &out.image.rgb[pixel * 3];
      for (int k = 0; k < 3; ++k)
        px[k] = static_cast<std::uint8_t>(std::lround(face_colour[f][k] * shade));
    }
  });
}

}  // namespace

Eigen::Vector3d ViewCamera::project(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - centre;
  const double x = (d.dot(right) / (half_height_mm * aspect) + 1) / 2 * width_px;
  const double y = (1 - d.dot(up) / half_height_mm) / 2 * height_px;
  return {x_offset_px + x, y, d.dot(dir) + eye_distance_mm};
}

bool RenderedViews::visible(std::size_t view, const Eigen::Vector3d& p, double tolerance_mm) const {
  if (view >= cameras.size()) return false;
  const ViewCamera& c = cameras[view];
  const Eigen::Vector3d q = c.project(p);
  const int col = static_cast<int>(std::floor(q.x())), row = static_cast<int>(std::floor(q.y()));
  float nearest = std::numeric_limits<float>::infinity();
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = col + dx, y = row + dy;
      if (x < c.x_offset_px || x >= c.x_offset_px + c.width_px || y < 0 || y >= c.height_px)
        continue;
      nearest = std::min(nearest, depth_mm[static_cast<std::size_t>(y) * image.width_px + x]);
    }
  return std::isfinite(nearest) && q.z() <= nearest + tolerance_mm;
}

RenderedViews render_views(const IndexedMesh& mesh, const std::vector<Rgb>& face_colour,
                           const RenderOptions& options) {
  if (face_colour.size() != mesh.triangles.size())
    throw UsageError("render: " + std::to_string(face_colour.size()) + " face colours for " +
                     std::to_string(mesh.triangles.size()) + " faces");
  if (options.view_width_px < 1 || options.view_height_px < 1 || options.view_directions.empty())
    throw UsageError("render: the image needs a positive size and at least one view");
  const int views = static_cast<int>(options.view_directions.size());
  RenderedViews out;
  RgbImage& image = out.image;
  image.width_px = options.view_width_px * views;
  image.height_px = options.view_height_px;
  image.rgb.resize(static_cast<std::size_t>(image.width_px) * image.height_px * 3);
  for (std::size_t i = 0; i < image.rgb.size(); ++i) image.rgb[i] = options.background[i % 3];
  out.depth_mm.assign(static_cast<std::size_t>(image.width_px) * image.height_px,
                      std::numeric_limits<float>::infinity());
  const BoundingBox box = options.use_frame_box ? options.frame_box : bounding_box(mesh);
  for (int view = 0; view < views; ++view) out.cameras.push_back(frame_view(box, options, view));
  if (mesh.triangles.empty()) return out;
  const EmbreeScene scene(mesh);
  for (const ViewCamera& camera : out.cameras) cast_view(scene, camera, face_colour, out);
  return out;
}

RgbImage render_face_colours(const IndexedMesh& mesh, const std::vector<Rgb>& face_colour,
                             const RenderOptions& options) {
  return render_views(mesh, face_colour, options).image;
}

void write_png(const RgbImage& image, const std::filesystem::path& path) {
  std::filesystem::path temp = path;
  temp += ".tmp";
  FILE* file = std::fopen(temp.c_str(), "wb");
  if (!file) throw IoError("cannot write " + temp.string());
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    std::filesystem::remove(temp);
    throw IoError("libpng failed writing " + path.string());
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, image.width_px, image.height_px, 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int row = 0; row < image.height_px; ++row)
    png_write_row(
        png, const_cast<png_bytep>(&image.rgb[static_cast<std::size_t>(row) * image.width_px * 3]));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(file) != 0) throw IoError("cannot finish " + temp.string() + " (disk full?)");
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec)
    throw IoError("cannot rename " + temp.string() + " to " + path.string() + ": " + ec.message());
}

Rgb stretch_colour(double stretch, double limit) {
  if (stretch > limit) return {220, 0, 220};
  const double t = std::clamp(limit > 1 ? (stretch - 1) / (limit - 1) : 0.0, 0.0, 1.0);
  // blue → cyan → green → yellow → red
  const double stops[5][3] = {
      {40, 70, 220}, {0, 190, 220}, {40, 200, 60}, {240, 220, 0}, {230, 30, 20}};
  const double s = t * 4;
  const int i = std::min(3, static_cast<int>(s));
  const double u = s - i;
  Rgb c;
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<std::uint8_t>(std::lround(stops[i][k] * (1 - u) + stops[i + 1][k] * u));
  return c;
}

std::vector<Rgb> stretch_face_colours(const std::vector<double>& face_stretch, double limit) {
  std::vector<Rgb> out(face_stretch.size());
  for (std::size_t f = 0; f < face_stretch.size(); ++f)
    out[f] = stretch_colour(face_stretch[f], limit);
  return out;
}

}  // namespace flexcast
