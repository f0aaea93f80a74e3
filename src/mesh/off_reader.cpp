// OFF reader (Geomview's Object File Format): OFF with the optional ST, C and
// N prefixes (texture coordinates, colours, normals per vertex), '#'
// comments, polygons of any size with optional face colours.
//
// Vertex lines hold: x y z [nx ny nz] [r g b [a]] [s t]. Coordinates are kept
// as float64, the value of the decimal text; colours as uchar when every one
// is an integer in 0..255, else float64.
#include <algorithm>
#include <cmath>
#include <vector>

#include "mesh/mesh_internal.hpp"

namespace normpack::mesh_detail {
namespace {

struct Line {
  std::vector<std::string_view> words;
  std::size_t number = 0;
};

class Lines {
 public:
  Lines(std::string_view bytes) : bytes_(bytes) {}

  // Next line with content (comments stripped), or false at the end.
  bool next(Line& out) {
    while (at_ < bytes_.size()) {
      std::size_t nl = bytes_.find('\n', at_);
      if (nl == std::string_view::npos) nl = bytes_.size();
      std::string_view l = bytes_.substr(at_, nl - at_);
      at_ = nl + 1;
      ++number_;
      if (const std::size_t h = l.find('#'); h != std::string_view::npos) l = l.substr(0, h);
      out.words.clear();
      std::size_t i = 0;
      while (i < l.size()) {
        while (i < l.size() && is_space(l[i])) ++i;
        std::size_t j = i;
        while (j < l.size() && !is_space(l[j])) ++j;
        if (j > i) out.words.push_back(l.substr(i, j - i));
        i = j;
      }
      if (!out.words.empty()) {
        out.number = number_;
        return true;
      }
    }
    return false;
  }
  std::size_t line() const { return number_; }
  std::size_t remaining_lines() const {
    if (at_ >= bytes_.size()) return 0;
    return static_cast<std::size_t>(std::count(bytes_.begin() + static_cast<std::ptrdiff_t>(at_), bytes_.end(), '\n')) + 1;
  }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
  std::string_view bytes_;
  std::size_t at_ = 0;
  std::size_t number_ = 0;
};

bool parse_u64(std::string_view s, std::uint64_t& v) {
  if (s.size() > 1 && s[0] == '+') s.remove_prefix(1);
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

MeshProperty column(std::string name, ScalarType type, const std::vector<double>& values) {
  MeshProperty p = make_scalar(std::move(name), type);
  p.data.resize(values.size() * size_of(type));
  for (std::size_t i = 0; i < values.size(); ++i) p.set_value(i, values[i]);
  return p;
}

ScalarType colour_type(const std::vector<std::vector<double>>& channels) {
  for (const auto& c : channels) {
    for (double v : c) {
      if (!(v >= 0 && v <= 255 && v == std::floor(v))) return ScalarType::float64;
    }
  }
  return ScalarType::uint8;
}

const char* kColour[4] = {"red", "green", "blue", "alpha"};

}  // namespace

Mesh read_off(std::string_view bytes, std::string_view name) {
  Lines lines(bytes);
  Line l;
  auto bad = [&](std::size_t line, const std::string& what) { fail_at_line(name, line, what); };
  if (!lines.next(l)) fail(name, "empty OFF file");

  // Keyword: [ST][C][N]OFF.
  std::string_view key = l.words[0];
  bool st = false, colour = false, normal = false;
  std::string_view k = key;
  if (k.starts_with("ST")) st = true, k.remove_prefix(2);
  if (k.starts_with("C")) colour = true, k.remove_prefix(1);
  if (k.starts_with("N")) normal = true, k.remove_prefix(1);
  if (k.starts_with("4") || k.starts_with("n")) bad(l.number, "unsupported OFF variant " + quote_token(key) + " (only [ST][C][N]OFF)");
  if (k != "OFF") bad(l.number, "not an OFF file (first word " + quote_token(key) + ")");
  std::vector<std::string_view> counts(l.words.begin() + 1, l.words.end());
  std::size_t counts_line = l.number;
  if (!counts.empty() && counts[0] == "BINARY") bad(l.number, "binary OFF is not supported");
  if (counts.empty()) {
    if (!lines.next(l)) bad(lines.line(), "truncated: no vertex and face counts");
    counts = l.words;
    counts_line = l.number;
  }
  if (counts.size() < 2 || counts.size() > 3) bad(counts_line, "malformed counts line (want 'VERTICES FACES [EDGES]')");
  std::uint64_t nv = 0, nf = 0, ne = 0;
  if (!parse_u64(counts[0], nv) || !parse_u64(counts[1], nf) || (counts.size() == 3 && !parse_u64(counts[2], ne))) {
    bad(counts_line, "counts must be non-negative integers");
  }
  (void)ne;  // the edge count is informational in OFF
  const std::size_t left = lines.remaining_lines();
  if (nv > left || nf > left || nv + nf > left) {
    bad(counts_line, "header claims " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                         " faces, but the file has only " + std::to_string(left) + " more lines");
  }

  // Vertices.
  std::vector<double> xyz[3], nrm[3], tex[2];
  std::vector<std::vector<double>> rgba;
  std::size_t ncolour = 0;
  for (int c = 0; c < 3; ++c) xyz[c].reserve(nv);
  const std::size_t fixed = 3 + (normal ? 3 : 0) + (st ? 2 : 0);
  for (std::uint64_t i = 0; i < nv; ++i) {
    if (!lines.next(l)) bad(lines.line(), "truncated: vertex " + std::to_string(i) + " of " + std::to_string(nv) + " missing");
    if (i == 0 && colour) {
      if (l.words.size() != fixed + 3 && l.words.size() != fixed + 4) {
        bad(l.number, "vertex 0: expected " + std::to_string(fixed + 3) + " or " + std::to_string(fixed + 4) +
                          " values for " + std::string(key) + ", found " + std::to_string(l.words.size()));
      }
      ncolour = l.words.size() - fixed;
      rgba.resize(ncolour);
    }
    const std::size_t want = fixed + ncolour;
    if (l.words.size() != want) {
      bad(l.number, "vertex " + std::to_string(i) + ": expected " + std::to_string(want) + " values, found " +
                        std::to_string(l.words.size()));
    }
    std::size_t w = 0;
    auto number = [&](bool finite) {
      double v = 0;
      const RealText read = parse_real(l.words[w], v);
      if (read == RealText::out_of_range)
        bad(l.number, "vertex " + std::to_string(i) + ": value out of range for double: " + quote_token(l.words[w]));
      if (read != RealText::ok) bad(l.number, "vertex " + std::to_string(i) + ": not a number: " + quote_token(l.words[w]));
      if (finite && !std::isfinite(v)) bad(l.number, "vertex " + std::to_string(i) + ": non-finite coordinate");
      ++w;
      return v;
    };
    for (auto& c : xyz) c.push_back(number(true));
    if (normal) {
      for (auto& c : nrm) c.push_back(number(false));
    }
    for (auto& c : rgba) c.push_back(number(false));
    if (st) {
      for (auto& c : tex) c.push_back(number(false));
    }
  }

  // Faces.
  MeshProperty indices = make_list("vertex_indices", ScalarType::uint8, ScalarType::int32);
  indices.offsets.reserve(nf + 1);
  std::vector<std::vector<double>> face_rgba;
  std::size_t face_colours = 0;
  std::size_t largest = 0;
  for (std::uint64_t f = 0; f < nf; ++f) {
    if (!lines.next(l)) bad(lines.line(), "truncated: face " + std::to_string(f) + " of " + std::to_string(nf) + " missing");
    std::uint64_t n = 0;
    if (!parse_u64(l.words[0], n)) bad(l.number, "face " + std::to_string(f) + ": corner count " + quote_token(l.words[0]) + " is not a non-negative integer");
    if (n > l.words.size() - 1) {
      bad(l.number, "face " + std::to_string(f) + ": " + std::to_string(n) + " corners announced, " +
                        std::to_string(l.words.size() - 1) + " values on the line");
    }
    const std::size_t extra = l.words.size() - 1 - n;
    if (f == 0) {
      if (extra != 0 && extra != 3 && extra != 4) bad(l.number, "face 0: " + std::to_string(extra) + " values after the indices (want 0, 3 or 4 colour values)");
      face_colours = extra;
      face_rgba.resize(extra);
    } else if (extra != face_colours) {
      bad(l.number, "face " + std::to_string(f) + ": " + std::to_string(extra) + " colour values, face 0 has " + std::to_string(face_colours));
    }
    largest = std::max<std::size_t>(largest, n);
    for (std::size_t k = 0; k < n; ++k) {
      std::uint64_t v;
      const std::string_view t = l.words[1 + k];
      if (!parse_u64(t, v)) bad(l.number, "face " + std::to_string(f) + ": index " + quote_token(t) + " is not a non-negative integer");
      if (v >= nv) bad(l.number, "face " + std::to_string(f) + ": vertex index " + std::to_string(v) + " out of range (" + std::to_string(nv) + " vertices)");
      const std::size_t old = indices.data.size();
      indices.data.resize(old + 4);
      store_scalar(ScalarType::int32, indices.data.data() + old, static_cast<double>(v));
    }
    indices.offsets.push_back(indices.offsets.back() + n);
    for (std::size_t c = 0; c < face_colours; ++c) {
      double v = 0;
      const RealText read = parse_real(l.words[1 + n + c], v);
      if (read == RealText::out_of_range)
        bad(l.number, "face " + std::to_string(f) + ": colour " + quote_token(l.words[1 + n + c]) + " out of range for double");
      if (read != RealText::ok)
        bad(l.number, "face " + std::to_string(f) + ": colour " + quote_token(l.words[1 + n + c]) + " is not a number");
      face_rgba[c].push_back(v);
    }
  }
  if (lines.next(l)) bad(l.number, "unexpected data after the last face");
  if (largest > 255) indices.count_type = ScalarType::int32;

  Mesh m;
  m.source_name = std::string(name);
  m.source_format = MeshFormat::off;
  MeshElement v;
  v.name = "vertex";
  v.count = nv;
  const char* xyz_names[3] = {"x", "y", "z"};
  const char* n_names[3] = {"nx", "ny", "nz"};
  for (int c = 0; c < 3; ++c) v.properties.push_back(column(xyz_names[c], ScalarType::float64, xyz[c]));
  if (normal) {
    for (int c = 0; c < 3; ++c) v.properties.push_back(column(n_names[c], ScalarType::float64, nrm[c]));
  }
  const ScalarType ct = colour_type(rgba);
  for (std::size_t c = 0; c < ncolour; ++c) v.properties.push_back(column(kColour[c], ct, rgba[c]));
  if (st) {
    v.properties.push_back(column("s", ScalarType::float64, tex[0]));
    v.properties.push_back(column("t", ScalarType::float64, tex[1]));
  }
  m.elements.push_back(std::move(v));
  MeshElement fe;
  fe.name = "face";
  fe.count = nf;
  fe.properties.push_back(std::move(indices));
  const ScalarType fct = colour_type(face_rgba);
  for (std::size_t c = 0; c < face_colours; ++c) fe.properties.push_back(column(kColour[c], fct, face_rgba[c]));
  m.elements.push_back(std::move(fe));
  return m;
}

}  // namespace normpack::mesh_detail
