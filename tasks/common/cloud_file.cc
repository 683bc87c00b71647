#include "cloud_file.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace equivbench {
namespace {

constexpr uint64_t kMaxPoints = 4'000'000'000;  // keeps WIDTH x HEIGHT and the byte counts from overflowing

std::vector<std::string> words_of(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

bool unsigned_of(const std::string& s, uint64_t* out) {
  if (s.empty() || s.size() > 19 || s.find_first_not_of("0123456789") != std::string::npos) return false;
  *out = std::stoull(s);
  return true;
}

bool number_of(const std::string& s) {
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}

// The header's lines (without '\r') and where the body starts; at most 64 lines of at most 4096 bytes.
bool read_header(std::ifstream& in, const char* last_key, std::vector<std::string>* lines, uint64_t* body_start) {
  std::string line;
  while (lines->size() < 64 && std::getline(in, line)) {
    *body_start += line.size() + 1;
    if (line.size() > 4096) return false;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines->push_back(line);
    if (line.rfind(last_key, 0) == 0) return true;
  }
  return false;
}

// ASCII body: exactly `rows` lines of `columns` numbers each (blank lines ignored), nothing after.
Status check_ascii_body(std::ifstream& in, const std::string& path, uint64_t rows, uint64_t columns, bool exact) {
  std::string line;
  uint64_t seen = 0;
  while (seen < rows && std::getline(in, line)) {
    const auto w = words_of(line);
    if (w.empty()) continue;
    if (w.size() != columns)
      return Status::error(path + ": point " + std::to_string(seen) + " has " + std::to_string(w.size()) +
                           " values, the header says " + std::to_string(columns));
    for (const auto& x : w)
      if (!number_of(x))
        return Status::error(path + ": point " + std::to_string(seen) + ": '" + x + "' is not a number");
    ++seen;
  }
  if (seen < rows)
    return Status::error(path + ": the header promises " + std::to_string(rows) + " points, the file has " +
                         std::to_string(seen) + ": truncated");
  while (exact && std::getline(in, line))
    if (!words_of(line).empty()) return Status::error(path + ": more points than the header's " + std::to_string(rows));
  return Status::success();
}

Status check_binary_body(const std::string& path, uint64_t body_start, uint64_t points, uint64_t point_bytes) {
  std::error_code ec;
  const uint64_t size = std::filesystem::file_size(path, ec);
  const uint64_t body = !ec && size > body_start ? size - body_start : 0, needed = points * point_bytes;
  if (body < needed)
    return Status::error(path + ": the header promises " + std::to_string(points) + " points (" +
                         std::to_string(needed) + " bytes) but the file has " + std::to_string(body) +
                         " bytes after it: truncated or not a cloud");
  return Status::success();
}

Status check_pcd(std::ifstream& in, const std::string& path) {
  std::vector<std::string> lines;
  uint64_t body_start = 0;
  if (!read_header(in, "DATA", &lines, &body_start))
    return Status::error(path + ": no DATA line in its header: not a PCD file");
  static const std::vector<std::string> order = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                                 "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  std::map<std::string, std::vector<std::string>> v;
  size_t next = 0;
  for (const auto& line : lines) {
    auto w = words_of(line);
    if (w.empty() || w[0][0] == '#') continue;
    size_t k = next;
    while (k < order.size() && order[k] != w[0]) ++k;
    if (k == order.size())
      return Status::error(path + ": header line '" + line.substr(0, 40) + "' is not a PCD v0.7 key in its place");
    w.erase(w.begin());
    v[order[k]] = w;
    next = k + 1;
  }
  for (const char* key : {"VERSION", "FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS", "DATA"})
    if (!v.count(key)) return Status::error(path + ": no " + std::string(key) + " line in its header");
  const auto& fields = v["FIELDS"];
  const size_t n = fields.size();
  if (v["VERSION"].size() != 1 || (v["VERSION"][0] != "0.7" && v["VERSION"][0] != ".7"))
    return Status::error(path + ": PCD version is not 0.7");
  if (!v.count("COUNT")) v["COUNT"].assign(n, "1");
  if (n == 0 || v["SIZE"].size() != n || v["TYPE"].size() != n || v["COUNT"].size() != n)
    return Status::error(path + ": its FIELDS, SIZE, TYPE and COUNT lines do not have one entry per field");
  uint64_t point_bytes = 0, columns = 0;
  int xyz = 0;
  for (size_t i = 0; i < n; ++i) {
    uint64_t size = 0, count = 0;
    const std::string& type = v["TYPE"][i];
    if (!unsigned_of(v["SIZE"][i], &size) || (size != 1 && size != 2 && size != 4 && size != 8) ||
        !unsigned_of(v["COUNT"][i], &count) || count == 0 || count > 1024 ||
        (type != "F" && type != "I" && type != "U") || (type == "F" && size != 4 && size != 8))
      return Status::error(path + ": field '" + fields[i] + "' has an invalid SIZE, TYPE or COUNT");
    if (fields[i] == "x" || fields[i] == "y" || fields[i] == "z") xyz += type == "F" && count == 1;
    point_bytes += size * count;
    columns += count;
  }
  if (xyz != 3) return Status::error(path + ": needs float fields x, y and z");
  uint64_t width = 0, height = 0, points = 0;
  if (v["WIDTH"].size() != 1 || v["HEIGHT"].size() != 1 || v["POINTS"].size() != 1 ||
      !unsigned_of(v["WIDTH"][0], &width) || !unsigned_of(v["HEIGHT"][0], &height) ||
      !unsigned_of(v["POINTS"][0], &points) || points == 0 || points > kMaxPoints || width == 0 || height == 0 ||
      width > kMaxPoints || height > kMaxPoints || width * height != points)
    return Status::error(path + ": WIDTH x HEIGHT is not POINTS, or POINTS is 0 or over " + std::to_string(kMaxPoints));
  if (v.count("VIEWPOINT")) {
    if (v["VIEWPOINT"].size() != 7) return Status::error(path + ": VIEWPOINT needs 7 numbers");
    for (const auto& x : v["VIEWPOINT"])
      if (!number_of(x)) return Status::error(path + ": VIEWPOINT needs 7 numbers");
  }
  const std::string mode = v["DATA"].size() == 1 ? v["DATA"][0] : "";
  if (mode == "ascii") return check_ascii_body(in, path, points, columns, true);
  if (mode == "binary") return check_binary_body(path, body_start, points, point_bytes);
  if (mode == "binary_compressed")
    return Status::error(path + ": binary_compressed PCD is not read (save the cloud as binary or ascii)");
  return Status::error(path + ": DATA must be ascii or binary");
}

uint64_t ply_type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

Status check_ply(std::ifstream& in, const std::string& path) {
  std::vector<std::string> lines;
  uint64_t body_start = 0;
  if (!read_header(in, "end_header", &lines, &body_start) || lines.empty() || lines[0] != "ply")
    return Status::error(path + ": not a PLY file (no 'ply' line, or no end_header)");
  std::string format;
  uint64_t vertices = 0, vertex_bytes = 0, columns = 0;
  int element = 0, xyz = 0;
  for (size_t i = 1; i < lines.size(); ++i) {
    const auto w = words_of(lines[i]);
    if (w.empty()) continue;
    if (w[0] == "comment" || w[0] == "obj_info" || w[0] == "end_header") continue;
    if (w[0] == "format") {
      if (w.size() != 3 || w[2] != "1.0" ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
        return Status::error(path + ": unknown PLY format line '" + lines[i].substr(0, 40) + "'");
      format = w[1];
    } else if (w[0] == "element") {
      ++element;
      if (w.size() != 3) return Status::error(path + ": malformed element line");
      if (element == 1 && (w[1] != "vertex" || !unsigned_of(w[2], &vertices) || vertices == 0 || vertices > kMaxPoints))
        return Status::error(path + ": the first element must be 'vertex' with 1 to " + std::to_string(kMaxPoints) +
                             " vertices");
    } else if (w[0] == "property") {
      if (element == 0) return Status::error(path + ": a property before any element");
      const bool list = w.size() == 5 && w[1] == "list";
      if (!list && (w.size() != 3 || ply_type_size(w[1]) == 0))
        return Status::error(path + ": malformed property line '" + lines[i].substr(0, 40) + "'");
      if (list && (ply_type_size(w[2]) == 0 || ply_type_size(w[3]) == 0))
        return Status::error(path + ": malformed list property line");
      if (element == 1) {
        if (list) return Status::error(path + ": a list property on the vertices");
        vertex_bytes += ply_type_size(w[1]);
        ++columns;
        if (w[2] == "x" || w[2] == "y" || w[2] == "z") xyz += w[1].rfind("float", 0) == 0 || w[1] == "double";
      }
    } else {
      return Status::error(path + ": unknown PLY header line '" + lines[i].substr(0, 40) + "'");
    }
  }
  if (format.empty()) return Status::error(path + ": no format line");
  if (xyz != 3) return Status::error(path + ": the vertices need float properties x, y and z");
  if (format == "ascii") return check_ascii_body(in, path, vertices, columns, element == 1);
  return check_binary_body(path, body_start, vertices, vertex_bytes);
}

}  // namespace

Status check_cloud_file(const std::string& path) {
  const auto dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  if (ext != ".pcd" && ext != ".ply") return Status::error(path + ": expected a .pcd or .ply file");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return Status::error(path + ": not found, or not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::error(path + ": cannot open");
  try {
    return ext == ".pcd" ? check_pcd(in, path) : check_ply(in, path);
  } catch (const std::exception& e) {  // a read error of the stream
    return Status::error(path + ": cannot read: " + e.what());
  }
}

}  // namespace equivbench
