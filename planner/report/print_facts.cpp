#include "planner/report/print_facts.h"

#include <Eigen/Geometry>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "planner/report/svg_plot.h"
#include "planner/text_format.h"

namespace flexcast {
namespace {

std::string row(const std::string& name, const std::string& value) {
  return "<tr><th>" + name + "</th><td>" + value + "</td></tr>\n";
}

float read_float(const char* p) {
  float f;
  std::memcpy(&f, p, sizeof f);
  return f;
}

// Triangle count and enclosed volume (divergence theorem) of a binary STL, streamed.
bool read_binary_stl(std::ifstream& in, std::uintmax_t bytes, MoldFileFacts& facts) {
  char header[84];
  if (!in.read(header, 84)) return false;
  std::uint32_t count;
  std::memcpy(&count, header + 80, 4);
  if (84 + 50 * static_cast<std::uintmax_t>(count) != bytes) return false;
  std::vector<char> block(50 * 4096);
  double six_v = 0;
  for (std::uint32_t done = 0; done < count;) {
    const std::uint32_t n = std::min<std::uint32_t>(4096, count - done);
    if (!in.read(block.data(), 50 * static_cast<std::streamsize>(n))) return false;
    for (std::uint32_t t = 0; t < n; ++t) {
      const char* p = block.data() + 50 * t + 12;
      Eigen::Vector3d v[3];
      for (int k = 0; k < 3; ++k)
        v[k] = Eigen::Vector3d(read_float(p + 12 * k), read_float(p + 12 * k + 4),
                               read_float(p + 12 * k + 8));
      six_v += v[0].dot(v[1].cross(v[2]));
    }
    done += n;
  }
  facts.triangles = count;
  facts.tpu_volume_ml = six_v / 6000.0;
  return true;
}

// The same for an ASCII STL: "vertex x y z" lines, three per facet.
bool read_ascii_stl(std::ifstream& in, MoldFileFacts& facts) {
  in.clear();
  in.seekg(0);
  double six_v = 0;
  Eigen::Vector3d v[3];
  int k = 0;
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string word;
    if (!(words >> word) || word != "vertex") continue;
    if (!(words >> v[k].x() >> v[k].y() >> v[k].z())) return false;
    if (++k == 3) {
      six_v += v[0].dot(v[1].cross(v[2]));
      ++facts.triangles;
      k = 0;
    }
  }
  facts.tpu_volume_ml = six_v / 6000.0;
  return facts.triangles > 0 && k == 0;
}

// The number after "= " on the first line of `text` that starts with `key`; -1 if none.
double comment_value(const std::string& text, const std::string& key) {
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    if (at != 0 && text[at - 1] != '\n') continue;
    const std::size_t eq = text.find("= ", at);
    if (eq == std::string::npos) return -1;
    try {
      return std::stod(text.substr(eq + 2, 32));
    } catch (const std::exception&) {
      return -1;
    }
  }
  return -1;
}

std::string comment_text(const std::string& text, const std::string& key) {
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    if (at != 0 && text[at - 1] != '\n') continue;
    const std::size_t eq = text.find("= ", at), end = text.find('\n', at);
    if (eq == std::string::npos || eq > end) return "";
    return text.substr(eq + 2, end == std::string::npos ? std::string::npos : end - eq - 2);
  }
  return "";
}

}  // namespace

MoldFileFacts read_mold_file_facts(const std::filesystem::path& stl) {
  MoldFileFacts facts;
  std::error_code ec;
  facts.stl_bytes = std::filesystem::file_size(stl, ec);
  if (ec) {
    facts.note = stl.filename().string() + " not found";
    return facts;
  }
  std::filesystem::path threemf = stl;
  threemf.replace_extension(".3mf");
  const std::uintmax_t size_3mf = std::filesystem::file_size(threemf, ec);
  facts.threemf_bytes = ec ? 0 : size_3mf;
  std::ifstream in(stl, std::ios::binary);
  facts.present = in && (read_binary_stl(in, facts.stl_bytes, facts) || read_ascii_stl(in, facts));
  if (!facts.present) facts.note = stl.filename().string() + " is not a readable STL";
  return facts;
}

GcodeFacts read_gcode_facts(const std::filesystem::path& gcode, double density_g_cm3) {
  GcodeFacts facts;
  std::error_code ec;
  facts.bytes = std::filesystem::file_size(gcode, ec);
  if (ec) {
    facts.note = gcode.filename().string() + " not found";
    return facts;
  }
  // PrusaSlicer writes its totals and its configuration after the last move: the tail holds them.
  std::ifstream in(gcode, std::ios::binary);
  const std::uintmax_t tail = std::min<std::uintmax_t>(facts.bytes, 256 * 1024);
  in.seekg(static_cast<std::streamoff>(facts.bytes - tail));
  std::string text(tail, '\0');
  in.read(text.data(), static_cast<std::streamsize>(tail));
  facts.print_time_text = comment_text(text, "; estimated printing time (normal mode)");
  facts.filament_mm = comment_value(text, "; filament used [mm]");
  facts.filament_cm3 = comment_value(text, "; filament used [cm3]");
  const double grams = comment_value(text, "; total filament used [g]");
  facts.filament_g = grams > 0 ? grams : facts.filament_cm3 * density_g_cm3;
  facts.present =
      !facts.print_time_text.empty() && facts.filament_mm >= 0 && facts.filament_cm3 >= 0;
  if (!facts.present) facts.note = gcode.filename().string() + " has no PrusaSlicer totals";
  return facts;
}

std::string mold_file_rows_html(const MoldFileFacts& f) {
  if (!f.present)
    return row("Mold file", "<span class=\"warning\">" + xml_escape(f.note) + "</span>");
  std::string files = "flexmold.stl " + file_size_text(f.stl_bytes);
  if (f.threemf_bytes > 0) files += ", flexmold.3mf " + file_size_text(f.threemf_bytes);
  return row("Mold file size", files) + row("Mold triangles", std::to_string(f.triangles)) +
         row("TPU volume (mold)", fixed_number(f.tpu_volume_ml, 1) + " ml");
}

std::string gcode_rows_html(const GcodeFacts& f) {
  if (!f.present)
    return row("Support G-code", "<span class=\"warning\">" + xml_escape(f.note) + "</span>");
  return row("Estimated print time (PrusaSlicer)", xml_escape(f.print_time_text)) +
         row("Filament (PLA)", fixed_number(f.filament_g, 0) + " g, " +
                                   fixed_number(f.filament_mm / 1000, 1) + " m (" +
                                   fixed_number(f.filament_cm3, 1) + " cm³)") +
         row("G-code size", file_size_text(f.bytes));
}

}  // namespace flexcast
