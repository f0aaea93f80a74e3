// OBJ reader through tinyobjloader (Debian libtinyobjloader-dev, its float64
// build): v (with optional colours), vt, vn and f with per-corner indices.
//
// tinyobjloader parses decimals to within a few float64 ulps. A column group
// (positions, normals, texcoords) whose every value is float-precision text
// (its shortest float32 form reads back to the same number) is stored as
// float32, so that writing it gives back the text; otherwise float64.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

#include "mesh/mesh_internal.hpp"

static_assert(sizeof(tinyobj::real_t) == 8, "normpack links tinyobjloader's float64 build");

namespace normpack::mesh_detail {
namespace {

bool float_precision(double v) {
  if (!std::isfinite(v)) return false;
  const float f = static_cast<float>(v);
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, f);
  double back = 0;
  std::from_chars(buf, r.ptr, back);
  const double ulp = std::abs(std::nextafter(v, std::numeric_limits<double>::infinity()) - v);
  return std::abs(back - v) <= 4 * ulp;
}

ScalarType storage_type(const std::vector<double>& values) {
  for (double v : values) {
    if (!float_precision(v)) return ScalarType::float64;
  }
  return ScalarType::float32;
}

// Properties `names` from interleaved `values` (stride = names.size()).
void add_columns(MeshElement& e, std::initializer_list<const char*> names, const std::vector<double>& values,
                 std::size_t stride, ScalarType type) {
  std::size_t c = 0;
  for (const char* n : names) {
    MeshProperty p = make_scalar(n, type);
    p.data.resize(e.count * size_of(type));
    for (std::size_t i = 0; i < e.count; ++i) p.set_value(i, values[i * stride + c]);
    e.properties.push_back(std::move(p));
    ++c;
  }
}

// The next blank-separated word of line `l` from `at` (moved past it);
// empty at the line's end.
std::string_view next_word(std::string_view l, std::size_t& at) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (at < l.size() && blank(l[at])) ++at;
  const std::size_t from = at;
  while (at < l.size() && !blank(l[at])) ++at;
  return l.substr(from, at - from);
}

// The statement keyword of a line (leading blanks removed): "v", "f", "g", ...
std::string_view keyword(std::string_view l) {
  std::size_t at = 0;
  return next_word(l, at);
}

// How many numbers a v, vn or vt line has, and the first four.
struct LineNumbers {
  std::size_t count = 0;
  double first[4] = {};
};

// tinyobjloader reads a malformed number as 0: check v, vn and vt first.
// Returns their numbers (none for other statements).
LineNumbers check_numbers(std::string_view l, std::string_view name, std::size_t line) {
  const std::string_view k = keyword(l);
  LineNumbers values;
  if (k != "v" && k != "vn" && k != "vt") return values;
  std::size_t at = k.size();
  for (std::string_view t = next_word(l, at); !t.empty(); t = next_word(l, at)) {
    double v = 0;
    const RealText read = parse_real(t, v);
    // Built by appending: GCC 12 warns (-Wrestrict, a false positive) on
    // the operator+ chain.
    const auto fail = [&](std::string_view what) {
      std::string message = "'";
      message.append(k).append("': ").append(what).append(" ").append(quote_token(t));
      fail_at_line(name, line, message);
    };
    if (read == RealText::not_a_number) fail("not a number:");
    if (read == RealText::out_of_range) fail("value out of range for double:");
    if (!std::isfinite(v)) fail("non-finite value");
    if (values.count < 4) values.first[values.count] = v;
    ++values.count;
  }
  const std::size_t need = k == "vt" ? 1 : 3;
  if (values.count < need) {
    fail_at_line(name, line, "'" + std::string(k) + "' needs at least " + std::to_string(need) + " values");
  }
  return values;
}

// What tinyobjloader reads past, or the mesh has no column for, gathered by
// kind (Mesh::not_kept): each kind with its number of lines and first line.
class NotKept {
 public:
  // What one statement leaves out: a whole statement of a kind the mesh
  // has no element for, or values past the ones kept. A w that is its
  // default (1 for v, 0 for vt) loses nothing, and neither does a vertex
  // without a colour among coloured ones (tinyobjloader gives it 1 1 1).
  void statement(std::string_view k, const LineNumbers& values, std::size_t line) {
    if (k.empty() || k[0] == '#' || k == "f") return;
    const std::size_t n = values.count;
    if (k == "v") {
      if (n == 4 && values.first[3] != 1.0) add("the w of 'v' lines", line, false);
      if (n == 5) add("'v' values past x y z (neither x y z w nor x y z r g b)", line, false);
      if (n > 6) add("'v' values past x y z r g b", line, false);
    } else if (k == "vn") {
      if (n > 3) add("'vn' values past nx ny nz", line, false);
    } else if (k == "vt") {
      if (n == 3 && values.first[2] != 0.0) add("the w of 'vt' lines", line, false);
      if (n > 3) add("'vt' values past u v w", line, false);
    } else {
      add(quote_token(k) + " lines", line, true);
    }
  }

  // Every kind of lost value, the first kShown kinds of statement, then the
  // other statements in one entry.
  std::vector<std::string> finish() const {
    const auto lines = [](std::size_t count, std::size_t first) {
      return " (" + std::to_string(count) + (count == 1 ? " line" : " lines") + ", the first on line " +
             std::to_string(first) + ")";
    };
    std::vector<std::string> out;
    std::size_t shown = 0, other_kinds = 0, other_lines = untracked_lines_, other_first = untracked_first_;
    for (const Kind& k : kinds_) {
      if (!k.statement || shown < kShown) {
        out.push_back(k.what + lines(k.lines, k.first));
        shown += k.statement;
        continue;
      }
      ++other_kinds;
      other_lines += k.lines;
      other_first = other_first ? std::min(other_first, k.first) : k.first;
    }
    if (other_lines) {
      out.push_back((untracked_lines_ ? "over " : "") + std::to_string(other_kinds) + " other kinds of statement" +
                    lines(other_lines, other_first));
    }
    return out;
  }

 private:
  // Kinds of statement are told apart up to kTracked, so that a text file
  // that is not OBJ (every line a new keyword) costs no memory per line;
  // the lines of kinds past those are counted together.
  static constexpr std::size_t kShown = 20, kTracked = 1000;
  struct Kind {
    std::string what;
    std::size_t lines, first;
    bool statement;
  };

  void add(std::string what, std::size_t line, bool statement) {
    auto it = index_.find(what);
    if (it == index_.end()) {
      if (statement && statements_ == kTracked) {
        ++untracked_lines_;
        if (!untracked_first_) untracked_first_ = line;
        return;
      }
      it = index_.emplace(what, kinds_.size()).first;
      kinds_.push_back({std::move(what), 0, line, statement});
      statements_ += statement;
    }
    ++kinds_[it->second].lines;
  }

  std::vector<Kind> kinds_;
  std::unordered_map<std::string, std::size_t> index_;
  std::size_t statements_ = 0, untracked_lines_ = 0, untracked_first_ = 0;
};

// tinyobjloader reads an index by atoi, so "3abc" is 3 and 4294967299
// wraps to 3: check each 'f' corner first (v, v/vt, v//vn or v/vt/vn, each
// a non-zero integer of 32 bits; the ranges are checked after parsing), and
// that a face has three corners (tinyobjloader drops shorter ones).
void check_face(std::string_view l, std::string_view name, std::size_t line) {
  if (l.size() < 2 || l[0] != 'f' || (l[1] != ' ' && l[1] != '\t')) return;
  std::size_t corners = 0;
  std::size_t at = 1;
  for (std::string_view corner = next_word(l, at); !corner.empty(); corner = next_word(l, at)) {
    const auto fail = [&](std::string_view why) {
      std::string message = "'f': ";
      message.append(why).append(" ").append(quote_token(corner));
      fail_at_line(name, line, message);
    };
    std::size_t part = 0, from = 0;
    for (std::size_t k = 0; k <= corner.size(); ++k) {
      if (k < corner.size() && corner[k] != '/') continue;
      const std::string_view index = corner.substr(from, k - from);
      if (++part > 3) fail("more than three indices in the corner");
      // The vertex index is required, the texture one may be empty only
      // before a normal index (v//vn), the normal one may not be empty.
      if (index.empty()) {
        if (part != 2 || k == corner.size()) fail("an empty index in the corner");
      } else {
        std::int32_t v = 0;
        const auto r = std::from_chars(index.data(), index.data() + index.size(), v);
        if (r.ec == std::errc::result_out_of_range) fail("an index beyond 32 bits in the corner");
        if (r.ec != std::errc() || r.ptr != index.data() + index.size()) fail("not an integer index in the corner");
        if (v == 0) fail("index 0 (OBJ counts from 1) in the corner");
      }
      from = k + 1;
    }
    ++corners;
  }
  if (corners < 3) fail_at_line(name, line, "'f' needs at least 3 corners, has " + std::to_string(corners));
}

}  // namespace

Mesh read_obj(std::string_view bytes, std::string_view name) {
  // A UTF-8 byte order mark (as Windows tools write) marks the encoding, it
  // is no text: tinyobjloader would take it into the first keyword and lose
  // that statement (a vertex, shifting every index after it).
  if (bytes.starts_with("\xef\xbb\xbf")) bytes.remove_prefix(3);
  // Lines of the 'f' statements (to name the line of a bad face) and comments.
  Mesh m;
  m.source_name = std::string(name);
  m.source_format = MeshFormat::obj;
  std::vector<std::size_t> face_lines;
  NotKept not_kept;
  {
    std::size_t at = 0, number = 0;
    while (at < bytes.size()) {
      // Lines end as tinyobjloader ends them, at "\n", "\r\n" or a lone
      // "\r", so that line numbers and comments match what it parses.
      std::size_t end = bytes.find_first_of("\r\n", at);
      if (end == std::string_view::npos) end = bytes.size();
      std::string_view l = bytes.substr(at, end - at);
      at = end + 1;
      if (end < bytes.size() && bytes[end] == '\r' && at < bytes.size() && bytes[at] == '\n') ++at;
      ++number;
      std::size_t i = 0;
      while (i < l.size() && (l[i] == ' ' || l[i] == '\t')) ++i;
      l.remove_prefix(i);
      if (l.size() >= 2 && l[0] == 'f' && (l[1] == ' ' || l[1] == '\t')) face_lines.push_back(number);
      not_kept.statement(keyword(l), check_numbers(l, name, number), number);
      check_face(l, name, number);
      if (!l.empty() && l[0] == '#') {
        m.comments.push_back({"comment", std::string(l.substr(1)), 0, 0});
      }
      if (l.find('\0') != std::string_view::npos) fail_at_line(name, number, "NUL byte in an OBJ file");
    }
  }

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = true;
  config.mtl_search_path = "";
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(std::string(bytes), std::string(), config)) {
    std::string e = reader.Error();
    while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
    fail(name, "OBJ: " + (e.empty() ? std::string("tinyobjloader rejected the file") : e));
  }
  const tinyobj::attrib_t& a = reader.GetAttrib();
  const std::size_t nv = a.vertices.size() / 3, nn = a.normals.size() / 3, nt = a.texcoords.size() / 2;

  for (std::size_t i = 0; i < a.vertices.size(); ++i) {
    if (!std::isfinite(a.vertices[i])) fail(name, "OBJ: vertex " + std::to_string(i / 3) + ": non-finite coordinate");
  }

  MeshElement v;
  v.name = "vertex";
  v.count = nv;
  add_columns(v, {"x", "y", "z"}, a.vertices, 3, storage_type(a.vertices));
  bool coloured = false;
  if (a.colors.size() == a.vertices.size()) {
    for (double c : a.colors) coloured = coloured || c != 1.0;
  }
  if (coloured) add_columns(v, {"red", "green", "blue"}, a.colors, 3, storage_type(a.colors));
  m.elements.push_back(std::move(v));
  if (nn > 0) {
    MeshElement n;
    n.name = "normal";
    n.count = nn;
    add_columns(n, {"nx", "ny", "nz"}, a.normals, 3, storage_type(a.normals));
    m.elements.push_back(std::move(n));
  }
  if (nt > 0) {
    MeshElement t;
    t.name = "texcoord";
    t.count = nt;
    add_columns(t, {"u", "v"}, a.texcoords, 2, storage_type(a.texcoords));
    m.elements.push_back(std::move(t));
  }

  std::size_t faces = 0;
  bool any_normal = false, any_tex = false;
  for (const auto& s : reader.GetShapes()) {
    faces += s.mesh.num_face_vertices.size();
    std::size_t corners = 0;
    for (const unsigned char c : s.mesh.num_face_vertices) corners += c;
    if (corners != s.mesh.indices.size()) fail(name, "OBJ: a face has more than 255 corners (tinyobjloader's limit)");
    for (const auto& ix : s.mesh.indices) {
      any_normal = any_normal || ix.normal_index >= 0;
      any_tex = any_tex || ix.texcoord_index >= 0;
    }
  }
  const bool lines_known = face_lines.size() == faces;
  MeshProperty vi = make_list("vertex_indices", ScalarType::uint8, ScalarType::int32);
  MeshProperty ni = make_list("normal_indices", ScalarType::uint8, ScalarType::int32);
  MeshProperty ti = make_list("texcoord_indices", ScalarType::uint8, ScalarType::int32);
  std::size_t f = 0;
  for (const auto& s : reader.GetShapes()) {
    std::size_t at = 0;
    for (const unsigned char corners : s.mesh.num_face_vertices) {
      auto bad = [&](const std::string& what) {
        const std::string msg = "face " + std::to_string(f) + ": " + what;
        if (lines_known) fail_at_line(name, face_lines[f], msg);
        fail(name, msg);
      };
      for (std::size_t k = 0; k < corners; ++k) {
        const tinyobj::index_t& ix = s.mesh.indices[at + k];
        if (ix.vertex_index < 0 || static_cast<std::size_t>(ix.vertex_index) >= nv) {
          bad("vertex index out of range (" + std::to_string(nv) + " vertices)");
        }
        if (ix.normal_index < -1 || (ix.normal_index >= 0 && static_cast<std::size_t>(ix.normal_index) >= nn)) {
          bad("normal index out of range (" + std::to_string(nn) + " normals)");
        }
        if (ix.texcoord_index < -1 || (ix.texcoord_index >= 0 && static_cast<std::size_t>(ix.texcoord_index) >= nt)) {
          bad("texture coordinate index out of range (" + std::to_string(nt) + " coordinates)");
        }
        auto push = [](MeshProperty& p, int value) {
          const std::size_t old = p.data.size();
          p.data.resize(old + 4);
          store_scalar(ScalarType::int32, p.data.data() + old, value);
        };
        push(vi, ix.vertex_index);
        push(ni, ix.normal_index);
        push(ti, ix.texcoord_index);
      }
      vi.offsets.push_back(vi.offsets.back() + corners);
      ni.offsets.push_back(ni.offsets.back() + corners);
      ti.offsets.push_back(ti.offsets.back() + corners);
      at += corners;
      ++f;
    }
  }
  MeshElement fe;
  fe.name = "face";
  fe.count = faces;
  fe.properties.push_back(std::move(vi));
  if (any_normal) fe.properties.push_back(std::move(ni));
  if (any_tex) fe.properties.push_back(std::move(ti));
  m.elements.push_back(std::move(fe));
  m.not_kept = not_kept.finish();
  return m;
}

}  // namespace normpack::mesh_detail
