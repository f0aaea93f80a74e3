// PLY writer: the header as it was read (comments, obj_info, type spellings,
// element and property order), then the data in ascii or either binary order.
#include <algorithm>
#include <bit>
#include <ostream>
#include <sstream>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "mesh/mesh_internal.hpp"
#include "mesh/ply_stream.hpp"

namespace normpack {
namespace {

using mesh_detail::append_scalar_text;

std::string_view encoding_name(PlyEncoding e) {
  switch (e) {
    case PlyEncoding::ascii: return "ascii";
    case PlyEncoding::binary_little_endian: return "binary_little_endian";
    case PlyEncoding::binary_big_endian: return "binary_big_endian";
  }
  return "ascii";
}

std::string spelling(const std::string& s, ScalarType t) { return s.empty() ? std::string(type_name(t)) : s; }

bool is_word(std::string_view s) {
  return !s.empty() && std::none_of(s.begin(), s.end(), [](char c) {
    return c == ' ' || c == '\t' || mesh_detail::is_control_character(c);
  });
}

// What the PLY reader would refuse or read differently is refused here, so
// that every file written reads back as the same mesh (a hand-built mesh can
// hold any strings).
void check_header(const Mesh& m) {
  auto bad = [&](const std::string& what) {
    throw std::invalid_argument("cannot write " + (m.source_name.empty() ? std::string("mesh") : m.source_name) +
                                " as PLY: " + what);
  };
  if (m.line_ending != "\n" && m.line_ending != "\r\n") bad("the line ending must be \\n or \\r\\n");
  if (!is_word(m.ply_version)) bad("the version '" + m.ply_version + "' is not one printable word");
  for (const MeshComment& c : m.comments) {
    if (c.keyword != "comment" && c.keyword != "obj_info") bad("unknown comment keyword '" + c.keyword + "'");
    if (c.text.find('\n') != std::string::npos) bad("a comment holds a line break");
  }
  auto check_spelling = [&](const std::string& s, ScalarType t, const std::string& where) {
    if (!s.empty() && parse_scalar_type(s) != t) {
      bad(where + ": type spelling '" + s + "' does not name " + std::string(type_name(t)));
    }
  };
  // Names seen, so that checking n elements or properties takes time linear in n.
  std::unordered_set<std::string_view> element_names;
  for (std::size_t ei = 0; ei < m.elements.size(); ++ei) {
    const MeshElement& e = m.elements[ei];
    if (!is_word(e.name)) bad("element name '" + e.name + "' is not one printable word");
    if (!element_names.insert(e.name).second) bad("two elements are named '" + e.name + "'");
    std::unordered_set<std::string_view> property_names;
    for (std::size_t pi = 0; pi < e.properties.size(); ++pi) {
      const MeshProperty& p = e.properties[pi];
      const std::string where = "property " + e.name + "." + p.name;
      if (!is_word(p.name)) bad(where + ": the name is not one printable word");
      if (!property_names.insert(p.name).second) bad(where + " appears twice");
      check_spelling(p.type_spelling, p.type, where);
      if (p.is_list) check_spelling(p.count_spelling, p.count_type, where);
    }
  }
}

// An element as written: its properties less the skipped ones.
struct ElementView {
  const MeshElement* element;
  std::vector<const MeshProperty*> properties;
};

std::vector<ElementView> views_of(const Mesh& m, const mesh_detail::PlySkip& skip) {
  std::vector<ElementView> v;
  v.reserve(m.elements.size());
  for (std::size_t ei = 0; ei < m.elements.size(); ++ei) {
    ElementView e{&m.elements[ei], {}};
    e.properties.reserve(m.elements[ei].properties.size());
    for (std::size_t pi = 0; pi < m.elements[ei].properties.size(); ++pi) {
      if (ei == skip.element && std::find(skip.properties.begin(), skip.properties.end(), pi) != skip.properties.end())
        continue;
      e.properties.push_back(&m.elements[ei].properties[pi]);
    }
    v.push_back(std::move(e));
  }
  return v;
}

void append_header(std::string& out, const Mesh& m, const std::vector<ElementView>& views, PlyEncoding enc) {
  const std::string& le = m.line_ending;
  const std::size_t ne = m.elements.size();
  // Each comment's place, found once: slot[e][k] lists, in file order, the
  // comments after element e's line (k = 0) or after its k-th property, so
  // that the header is written in time linear in its lines. Element 0 is the
  // part before the first element, element ne + 1 the part after the last.
  // A comment past an element's last property goes after that property; one
  // on a property of an element that has none has no place and is not written.
  std::vector<std::vector<std::vector<std::size_t>>> slot(ne + 2);
  slot[0].resize(1);
  slot[ne + 1].resize(1);
  for (std::size_t ei = 0; ei < ne; ++ei) slot[ei + 1].resize(views[ei].properties.size() + 1);
  for (std::size_t i = 0; i < m.comments.size(); ++i) {
    const MeshComment& c = m.comments[i];
    if (c.element == 0 || c.element > ne) {
      slot[c.element == 0 ? 0 : ne + 1][0].push_back(i);
      continue;
    }
    auto& places = slot[c.element];
    const std::size_t props = places.size() - 1;
    if (c.property == 0) places[0].push_back(i);
    else if (props > 0) places[std::min(c.property, props)].push_back(i);
  }
  auto comments_at = [&](const std::vector<std::size_t>& list) {
    for (const std::size_t i : list) {
      const MeshComment& c = m.comments[i];
      // The reader needs a separator after the keyword; an OBJ comment
      // ("#text") may have none.
      const bool separated = c.text.empty() || c.text[0] == ' ' || c.text[0] == '\t';
      out += c.keyword + (separated ? "" : " ") + c.text + le;
    }
  };
  out += "ply" + le;
  out += "format " + std::string(encoding_name(enc)) + " " + m.ply_version + le;
  comments_at(slot[0][0]);
  for (std::size_t ei = 0; ei < ne; ++ei) {
    const MeshElement& e = *views[ei].element;
    out += "element " + e.name + " " + std::to_string(e.count) + le;
    comments_at(slot[ei + 1][0]);
    for (std::size_t pi = 0; pi < views[ei].properties.size(); ++pi) {
      const MeshProperty& p = *views[ei].properties[pi];
      if (p.is_list) {
        out += "property list " + spelling(p.count_spelling, p.count_type) + " " + spelling(p.type_spelling, p.type) +
               " " + p.name + le;
      } else {
        out += "property " + spelling(p.type_spelling, p.type) + " " + p.name + le;
      }
      comments_at(slot[ei + 1][pi + 1]);
    }
  }
  comments_at(slot[ne + 1][0]);
  out += "end_header" + le;
}

constexpr std::size_t kPieceBytes = std::size_t{1} << 20;

// Pieces of output: `text` fills up to kPieceBytes, then goes out.
struct Pieces {
  const mesh_detail::PlyOut& out;
  std::string text;
  void maybe_flush() {
    if (text.size() >= kPieceBytes) flush();
  }
  void flush() {
    if (!text.empty()) out(text);
    text.clear();
  }
};

void append_binary(std::string& out, const std::byte* p, std::size_t s, bool swap) {
  char b[8];
  std::memcpy(b, p, s);
  if (swap) std::reverse(b, b + s);
  out.append(b, s);
}

// Rows of an element whose properties are all scalars, in the host's byte
// order: each row's values copied side by side into whole pieces, the bulk
// of a binary mesh (vertices).
void append_scalar_rows(Pieces& pieces, const ElementView& v) {
  struct Column {
    const std::byte* data;
    std::size_t size;
  };
  std::vector<Column> cols;
  std::size_t row_bytes = 0;
  for (const MeshProperty* p : v.properties) {
    cols.push_back({p->data.data(), size_of(p->type)});
    row_bytes += size_of(p->type);
  }
  const std::size_t rows_per_piece = std::max<std::size_t>(1, kPieceBytes / row_bytes);
  for (std::size_t r0 = 0; r0 < v.element->count; r0 += rows_per_piece) {
    const std::size_t rows = std::min(rows_per_piece, v.element->count - r0);
    const std::size_t at = pieces.text.size();
    pieces.text.resize(at + rows * row_bytes);
    char* dst = pieces.text.data() + at;
    for (std::size_t r = r0; r < r0 + rows; ++r)
      for (const Column& c : cols) {
        switch (c.size) {  // constant sizes: the copies compile to single moves
          case 1: std::memcpy(dst, c.data + r, 1); break;
          case 2: std::memcpy(dst, c.data + 2 * r, 2); break;
          case 4: std::memcpy(dst, c.data + 4 * r, 4); break;
          default: std::memcpy(dst, c.data + 8 * r, 8); break;
        }
        dst += c.size;
      }
    pieces.flush();
  }
}

// An element of one list of 4-byte items counted by a byte (faces), in the
// host's byte order: each row's count (stored as the general loop stores
// it) and items copied straight into the piece. False for any other element.
bool append_small_lists(Pieces& pieces, const ElementView& v) {
  if (v.properties.size() != 1) return false;
  const MeshProperty& p = *v.properties[0];
  if (!p.is_list || size_of(p.count_type) != 1 || size_of(p.type) != 4) return false;
  const std::byte* items = p.data.data();
  for (std::size_t r = 0; r < v.element->count; ++r) {
    const std::uint64_t n = p.offsets[r + 1] - p.offsets[r];
    std::string& out = pieces.text;
    const std::size_t at = out.size();
    out.resize(at + 1 + 4 * n);
    std::byte cb[8];
    mesh_detail::store_scalar(p.count_type, cb, static_cast<double>(n));
    out[at] = static_cast<char>(cb[0]);
    if (n == 3) std::memcpy(out.data() + at + 1, items + 4 * p.offsets[r], 12);
    else std::memcpy(out.data() + at + 1, items + 4 * p.offsets[r], 4 * n);
    pieces.maybe_flush();
  }
  return true;
}

void append_data(Pieces& pieces, const Mesh& m, const std::vector<ElementView>& views, PlyEncoding enc) {
  const bool ascii = enc == PlyEncoding::ascii;
  const bool swap = (enc == PlyEncoding::binary_big_endian) != (std::endian::native == std::endian::big);
  std::string& out = pieces.text;
  for (const ElementView& v : views) {
    const MeshElement& e = *v.element;
    if (v.properties.empty()) continue;
    if (!ascii && !swap &&
        std::none_of(v.properties.begin(), v.properties.end(), [](const MeshProperty* p) { return p->is_list; })) {
      append_scalar_rows(pieces, v);
      continue;
    }
    if (!ascii && !swap && append_small_lists(pieces, v)) continue;
    for (std::size_t r = 0; r < e.count; ++r) {
      bool first = true;
      for (const MeshProperty* pp : v.properties) {
        const MeshProperty& p = *pp;
        const std::size_t s = size_of(p.type);
        if (!p.is_list) {
          const std::byte* val = p.data.data() + r * s;
          if (ascii) {
            if (!first) out += ' ';
            append_scalar_text(out, p.type, val);
          } else {
            append_binary(out, val, s, swap);
          }
          first = false;
          continue;
        }
        const std::uint64_t n = p.offsets[r + 1] - p.offsets[r];
        std::byte cb[8];
        mesh_detail::store_scalar(p.count_type, cb, static_cast<double>(n));
        if (ascii) {
          if (!first) out += ' ';
          append_scalar_text(out, p.count_type, cb);
        } else {
          append_binary(out, cb, size_of(p.count_type), swap);
        }
        first = false;
        const std::byte* items = p.data.data() + p.offsets[r] * s;
        for (std::uint64_t k = 0; k < n; ++k) {
          if (ascii) {
            out += ' ';
            append_scalar_text(out, p.type, items + k * s);
          } else {
            append_binary(out, items + k * s, s, swap);
          }
        }
      }
      if (ascii) {
        if (e.ascii_trailing_space) out += ' ';
        out += m.line_ending;
      }
      pieces.maybe_flush();
    }
  }
}

}  // namespace

namespace mesh_detail {

void write_ply_pieces(const Mesh& mesh, PlyEncoding encoding, const PlyOut& out, const PlySkip& skip) {
  check_consistent(mesh);
  check_header(mesh);
  const std::vector<ElementView> views = views_of(mesh, skip);
  Pieces pieces{out, {}};
  pieces.text.reserve(kPieceBytes + 4096);
  append_header(pieces.text, mesh, views, encoding);
  append_data(pieces, mesh, views, encoding);
  pieces.flush();
}

}  // namespace mesh_detail

std::string write_ply_to_string(const Mesh& mesh, PlyEncoding encoding) {
  std::string s;
  mesh_detail::write_ply_pieces(mesh, encoding, [&](std::string_view piece) { s.append(piece); });
  return s;
}

void write_ply(const Mesh& mesh, std::ostream& out, PlyEncoding encoding) {
  mesh_detail::write_ply_pieces(mesh, encoding, [&](std::string_view piece) {
    out.write(piece.data(), static_cast<std::streamsize>(piece.size()));
  });
}

}  // namespace normpack
