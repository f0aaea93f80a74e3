// PLY reader: ascii, binary_little_endian and binary_big_endian (Turk, "The
// PLY polygon file format", 1994), into the lossless model of mesh.hpp.
//
// Nothing is allocated from a header's word alone: every element count is
// first checked against the bytes that remain (each row needs at least its
// fixed-size part, or two characters per value in ascii).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <unordered_set>
#include <vector>

#include "mesh/mesh_internal.hpp"
#include "util/huge_pages.hpp"

namespace normpack::mesh_detail {
namespace {

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool parse_u64(std::string_view s, std::uint64_t& v) {
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// A control character in a name would not survive being written and read
// back (a '\r' before the line end is taken as part of the line ending), and
// no other tool would read it as a name: a header line other than a comment
// is refused when it holds one.
std::optional<std::size_t> control_character(std::string_view l) {
  for (std::size_t i = 0; i < l.size(); ++i) {
    if (is_control_character(l[i])) return i;
  }
  return std::nullopt;
}

// What a property's values must satisfy.
enum class Check : std::uint8_t { none, finite_coordinate, face_index };

struct Reader {
  std::string_view bytes;
  std::string_view name;
  Mesh mesh;
  PlyEncoding encoding = PlyEncoding::ascii;
  std::size_t pos = 0;
  std::size_t line = 1;  // ascii data: current line

  std::vector<std::vector<Check>> checks;  // per element, per property
  std::uint64_t vertex_rows = 0;

  void parse_header();
  void read_binary();
  bool read_scalar_rows(MeshElement& e, const std::vector<Check>& element_checks);
  bool read_small_lists(MeshElement& e, const std::vector<Check>& element_checks);
  void read_ascii();
  // Refuses an element whose rows cannot fit in the bytes that remain (at
  // most `fit` rows, each described by `row` for the message) before
  // anything is allocated, then sizes its columns.
  void start_element(MeshElement& e, std::size_t fit, const std::string& row);

  [[noreturn]] void bad_byte(std::size_t at, const std::string& what) const { fail_at_byte(name, at, what); }
  [[noreturn]] void bad_line(std::size_t at, const std::string& what) const { fail_at_line(name, at, what); }

  std::string where(const MeshElement& e, std::size_t row, const MeshProperty& p) const {
    return "element " + quote_token(e.name) + " row " + std::to_string(row) + " property " + quote_token(p.name);
  }

  // Checks one value; `report` throws with the right position.
  template <class Report>
  void check_value(Check c, const MeshElement& e, std::size_t row, const MeshProperty& p, double v,
                   Report report) const {
    if (c == Check::finite_coordinate && !std::isfinite(v)) {
      report(where(e, row, p) + ": non-finite coordinate");
    }
    if (c == Check::face_index) {
      const double lo = e.name == "tristrips" ? -1 : 0;
      if (!(v >= lo && v < static_cast<double>(vertex_rows))) {
        report(where(e, row, p) + ": vertex index " + std::to_string(static_cast<long long>(v)) +
               " out of range (" + std::to_string(vertex_rows) + " vertices)");
      }
    }
  }
};

void Reader::parse_header() {
  std::size_t at = 0;
  std::size_t lineno = 0;
  bool have_format = false;
  // Names seen so far, so that a header of n elements or properties is read
  // in time linear in n; they view `bytes`, which outlives the parse.
  std::unordered_set<std::string_view> element_names;
  std::unordered_set<std::string_view> property_names;  // of the last element
  for (;;) {
    ++lineno;
    const std::size_t nl = bytes.find('\n', at);
    if (nl == std::string_view::npos) {
      bad_line(lineno, lineno == 1 ? "not a PLY file (no header line)" : "header ends without end_header");
    }
    const std::string_view raw = bytes.substr(at, nl - at);
    std::string_view l = raw;
    const bool cr = !l.empty() && l.back() == '\r';
    if (cr) l.remove_suffix(1);
    at = nl + 1;
    if (lineno == 1) {
      if (l != "ply") bad_line(1, "not a PLY file (first line is not 'ply')");
      mesh.line_ending = cr ? "\r\n" : "\n";
      continue;
    }
    const auto w = split_words(l);
    if (w.empty()) bad_line(lineno, "empty header line");
    const std::string_view key = w[0];
    if (key == "comment" || key == "obj_info") {
      // Free text up to the file's line ending: a '\r' before the '\n' of a
      // file whose lines end in '\n' belongs to the text, so that it is
      // written back as it was.
      const std::string_view body = mesh.line_ending == "\n" ? raw : l;
      MeshComment c;
      c.keyword = std::string(key);
      c.text = std::string(body.substr(body.find(key) + key.size()));
      c.element = mesh.elements.size();
      c.property = mesh.elements.empty() ? 0 : mesh.elements.back().properties.size();
      mesh.comments.push_back(std::move(c));
      continue;
    }
    if (const auto bad = control_character(l)) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", static_cast<unsigned char>(l[*bad]));
      bad_line(lineno, std::string("control character ") + hex + " at column " + std::to_string(*bad + 1) +
                           " (header keywords, names and numbers are printable text)");
    }
    if (key == "format") {
      if (have_format) bad_line(lineno, "second format line");
      if (!mesh.elements.empty()) bad_line(lineno, "format line after an element");
      if (w.size() != 3) bad_line(lineno, "malformed format line (want 'format ENCODING VERSION')");
      if (w[1] == "ascii") {
        encoding = PlyEncoding::ascii;
      } else if (w[1] == "binary_little_endian") {
        encoding = PlyEncoding::binary_little_endian;
      } else if (w[1] == "binary_big_endian") {
        encoding = PlyEncoding::binary_big_endian;
      } else {
        bad_line(lineno, "unknown PLY encoding " + quote_token(w[1]));
      }
      // 1.0 is the only PLY version there is: what another would mean is
      // not known. Its spelling ("1", "1.0") is kept.
      if (double version = 0; parse_real(w[2], version) != RealText::ok || version != 1.0)
        bad_line(lineno, "unsupported PLY version " + quote_token(w[2]) + " (1.0 is the only one)");
      mesh.ply_version = std::string(w[2]);
      have_format = true;
    } else if (key == "element") {
      if (!have_format) bad_line(lineno, "element before the format line");
      std::uint64_t count = 0;
      if (w.size() != 3) bad_line(lineno, "malformed element line (want 'element NAME COUNT')");
      if (!parse_u64(w[2], count)) bad_line(lineno, "element count " + quote_token(w[2]) + " is not a non-negative integer");
      if (count > std::numeric_limits<std::size_t>::max() / 16) bad_line(lineno, "element count " + std::string(w[2]) + " is too large");
      if (!element_names.insert(w[1]).second) bad_line(lineno, "duplicate element " + quote_token(w[1]));
      property_names.clear();
      MeshElement e;
      e.name = std::string(w[1]);
      e.count = static_cast<std::size_t>(count);
      mesh.elements.push_back(std::move(e));
      checks.emplace_back();
    } else if (key == "property") {
      if (mesh.elements.empty()) bad_line(lineno, "property before any element");
      MeshElement& e = mesh.elements.back();
      MeshProperty p;
      if (w.size() >= 2 && w[1] == "list") {
        if (w.size() != 5) bad_line(lineno, "malformed list property (want 'property list COUNTTYPE TYPE NAME')");
        const auto ct = parse_scalar_type(w[2]);
        const auto it = parse_scalar_type(w[3]);
        if (!ct) bad_line(lineno, "unknown type " + quote_token(w[2]));
        if (!it) bad_line(lineno, "unknown type " + quote_token(w[3]));
        if (!is_integer(*ct)) bad_line(lineno, "list count type " + quote_token(w[2]) + " is not an integer type");
        p = make_list(std::string(w[4]), *ct, *it);
        p.count_spelling = std::string(w[2]);
        p.type_spelling = std::string(w[3]);
      } else {
        if (w.size() != 3) bad_line(lineno, "malformed property line (want 'property TYPE NAME')");
        const auto t = parse_scalar_type(w[1]);
        if (!t) bad_line(lineno, "unknown type " + quote_token(w[1]));
        p = make_scalar(std::string(w[2]), *t);
        p.type_spelling = std::string(w[1]);
      }
      const std::string_view pname = w[1] == "list" ? w[4] : w[2];
      if (!property_names.insert(pname).second) bad_line(lineno, "duplicate property " + quote_token(p.name) + " in element " + quote_token(e.name));
      Check c = Check::none;
      if (e.name == "vertex" && !p.is_list && (p.name == "x" || p.name == "y" || p.name == "z")) {
        c = Check::finite_coordinate;
      }
      if (is_face_index_list(e.name, p.name)) {
        if (!p.is_list) bad_line(lineno, "face property " + quote_token(p.name) + " must be a list");
        if (!is_integer(p.type)) bad_line(lineno, "face indices must have an integer type, not " + quote_token(w[3]));
        c = Check::face_index;
      }
      e.properties.push_back(std::move(p));
      checks.back().push_back(c);
    } else if (key == "end_header") {
      if (w.size() != 1) bad_line(lineno, "text after end_header");
      if (!have_format) bad_line(lineno, "no format line");
      break;
    } else {
      bad_line(lineno, "unknown header keyword " + quote_token(key));
    }
  }
  pos = at;
  line = lineno + 1;
  mesh.ply_encoding = encoding;
  if (const MeshElement* v = mesh.find("vertex")) vertex_rows = v->count;
}

void Reader::start_element(MeshElement& e, std::size_t fit, const std::string& row) {
  const std::size_t n = bytes.size();
  if (e.count > fit) {
    const std::string what = "element " + quote_token(e.name) + " declares " + std::to_string(e.count) + " rows of " +
                             row + ", but only " + std::to_string(n - pos) + " bytes remain (file is " +
                             std::to_string(n) + " bytes)";
    if (encoding == PlyEncoding::ascii) bad_line(line, what);
    bad_byte(pos, what);
  }
  for (auto& p : e.properties) {
    if (p.is_list) {
      util::reserve_huge(p.offsets, e.count + 1);
      // An element of one list (faces): room for triangles, within what the
      // file can hold, since growing by doubling copies the rest. Not for
      // elements of several lists, whose items share those bytes.
      if (encoding != PlyEncoding::ascii && e.properties.size() == 1)
        util::reserve_huge(p.data, std::min(n - pos, e.count * 3 * size_of(p.type)));
    } else {
      util::reserve_huge(p.data, e.count * size_of(p.type));
      p.data.resize(e.count * size_of(p.type));
    }
  }
}

void byteswap_in_place(std::byte* p, std::size_t n) { std::reverse(p, p + n); }

// An element of scalars only, in the host's byte order, whose rows are all
// there: copied column by column in one tight pass (the vertices of a large
// mesh), its checks on the copied values. False for any other element, and
// for one with a bad value, pos unmoved: the general loop below then reads it
// and names the first thing wrong, in file order.
bool Reader::read_scalar_rows(MeshElement& e, const std::vector<Check>& element_checks) {
  std::size_t row_bytes = 0;
  for (const MeshProperty& p : e.properties) {
    if (p.is_list) return false;
    row_bytes += size_of(p.type);
  }
  if (e.count > (bytes.size() - pos) / row_bytes) return false;
  const auto* src = reinterpret_cast<const std::byte*>(bytes.data()) + pos;
  for (std::size_t pi = 0, offset = 0; pi < e.properties.size(); ++pi) {
    MeshProperty& p = e.properties[pi];
    const std::size_t s = size_of(p.type);
    std::byte* dst = p.data.data();
    const std::byte* from = src + offset;
    switch (s) {  // constant sizes: each copy is one move
      case 1: for (std::size_t r = 0; r < e.count; ++r) std::memcpy(dst + r, from + r * row_bytes, 1); break;
      case 2: for (std::size_t r = 0; r < e.count; ++r) std::memcpy(dst + 2 * r, from + r * row_bytes, 2); break;
      case 4: for (std::size_t r = 0; r < e.count; ++r) std::memcpy(dst + 4 * r, from + r * row_bytes, 4); break;
      default: for (std::size_t r = 0; r < e.count; ++r) std::memcpy(dst + 8 * r, from + r * row_bytes, 8); break;
    }
    if (element_checks[pi] != Check::none) {
      bool bad = false;
      for (std::size_t r = 0; r < e.count && !bad; ++r)
        check_value(element_checks[pi], e, r, p, load_scalar(p.type, dst + r * s), [&](const std::string&) { bad = true; });
      // The general loop names the first bad value in file order.
      if (bad) return false;
    }
    offset += s;
  }
  pos += e.count * row_bytes;
  return true;
}

// An element of one list of 32-bit integers counted by a byte (the faces of
// a large mesh), in the host's byte order: read in one tight pass, the face
// indices checked as integers. False, pos and the columns as they were, at
// anything else or anything wrong: the general loop then names it.
bool Reader::read_small_lists(MeshElement& e, const std::vector<Check>& element_checks) {
  if (e.properties.size() != 1) return false;
  MeshProperty& p = e.properties[0];
  if (!p.is_list || size_of(p.count_type) != 1 || !is_integer(p.count_type) || size_of(p.type) != 4 ||
      !is_integer(p.type))
    return false;
  if (p.count_type == ScalarType::int8) return false;  // a negative count: the general loop says so
  const bool item_signed = p.type == ScalarType::int32;
  const Check c = element_checks[0];
  if (c != Check::none && c != Check::face_index) return false;
  const std::int64_t lo = e.name == "tristrips" ? -1 : 0, hi = static_cast<std::int64_t>(vertex_rows);
  const std::size_t data0 = p.data.size(), offsets0 = p.offsets.size();
  const auto* src = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t n = bytes.size();
  std::size_t at = pos;
  bool ok = true;
  for (std::size_t r = 0; r < e.count && ok; ++r) {
    if (at >= n) {
      ok = false;
      break;
    }
    const std::size_t items = src[at++];
    if (items * 4 > n - at) {
      ok = false;
      break;
    }
    const std::size_t old = p.data.size();
    p.data.resize(old + items * 4);
    if (items == 3) std::memcpy(p.data.data() + old, src + at, 12);  // triangles: one fixed-size move
    else std::memcpy(p.data.data() + old, src + at, items * 4);
    if (c == Check::face_index)
      for (std::size_t k = 0; k < items; ++k) {
        std::int64_t v;
        if (item_signed) {
          std::int32_t x;
          std::memcpy(&x, src + at + 4 * k, 4);
          v = x;
        } else {
          std::uint32_t x;
          std::memcpy(&x, src + at + 4 * k, 4);
          v = x;
        }
        if (v < lo || v >= hi) ok = false;
      }
    at += items * 4;
    p.offsets.push_back(p.offsets.back() + items);
  }
  if (!ok) {
    p.data.resize(data0);
    p.offsets.resize(offsets0);
    return false;
  }
  pos = at;
  return true;
}

void Reader::read_binary() {
  const bool big = encoding == PlyEncoding::binary_big_endian;
  const bool swap = big != (std::endian::native == std::endian::big);
  const std::size_t n = bytes.size();
  const auto* src = reinterpret_cast<const std::byte*>(bytes.data());
  for (std::size_t ei = 0; ei < mesh.elements.size(); ++ei) {
    MeshElement& e = mesh.elements[ei];
    if (e.properties.empty()) continue;
    std::size_t min_row = 0;
    for (const auto& p : e.properties) min_row += size_of(p.is_list ? p.count_type : p.type);
    start_element(e, (n - pos) / min_row, "at least " + std::to_string(min_row) + " bytes");
    if (!swap && (read_scalar_rows(e, checks[ei]) || read_small_lists(e, checks[ei]))) continue;
    for (std::size_t r = 0; r < e.count; ++r) {
      for (std::size_t pi = 0; pi < e.properties.size(); ++pi) {
        MeshProperty& p = e.properties[pi];
        const Check c = checks[ei][pi];
        const std::size_t start = pos;
        auto report = [&](const std::string& what) { bad_byte(start, what); };
        if (!p.is_list) {
          const std::size_t s = size_of(p.type);
          if (n - pos < s) {
            bad_byte(pos, "truncated data: " + where(e, r, p) + " needs " + std::to_string(s) + " bytes, " +
                              std::to_string(n - pos) + " remain");
          }
          std::byte* dst = p.data.data() + r * s;
          std::memcpy(dst, src + pos, s);
          if (swap) byteswap_in_place(dst, s);
          pos += s;
          if (c != Check::none) check_value(c, e, r, p, load_scalar(p.type, dst), report);
          continue;
        }
        const std::size_t cs = size_of(p.count_type);
        if (n - pos < cs) {
          bad_byte(pos, "truncated data: " + where(e, r, p) + " list count needs " + std::to_string(cs) +
                            " bytes, " + std::to_string(n - pos) + " remain");
        }
        std::byte cb[8];
        std::memcpy(cb, src + pos, cs);
        if (swap) byteswap_in_place(cb, cs);
        const double count = load_scalar(p.count_type, cb);
        if (count < 0) bad_byte(pos, where(e, r, p) + ": negative list count " + std::to_string(static_cast<long long>(count)));
        pos += cs;
        const std::size_t items = static_cast<std::size_t>(count);
        const std::size_t s = size_of(p.type);
        if (items > (n - pos) / s) {
          bad_byte(start, "truncated data: " + where(e, r, p) + " lists " + std::to_string(items) + " items of " +
                              std::to_string(s) + " bytes, but only " + std::to_string(n - pos) + " bytes remain");
        }
        const std::size_t old = p.data.size();
        p.data.resize(old + items * s);
        if (items) std::memcpy(p.data.data() + old, src + pos, items * s);
        for (std::size_t k = 0; k < items; ++k) {
          std::byte* item = p.data.data() + old + k * s;
          if (swap) byteswap_in_place(item, s);
          if (c != Check::none) {
            const std::size_t item_at = pos + k * s;
            check_value(c, e, r, p, load_scalar(p.type, item), [&](const std::string& what) { bad_byte(item_at, what); });
          }
        }
        pos += items * s;
        p.offsets.push_back(p.offsets.back() + items);
      }
    }
  }
  if (pos != n) bad_byte(pos, std::to_string(n - pos) + " unexpected bytes after the last element");
}

// ---- ascii ------------------------------------------------------------------

struct Token {
  std::string_view text;
  std::size_t line;
};

void Reader::read_ascii() {
  const std::size_t n = bytes.size();
  auto skip_space = [&] {
    while (pos < n) {
      const char ch = bytes[pos];
      if (ch == '\n') {
        ++line;
      } else if (ch != ' ' && ch != '\t' && ch != '\r') {
        break;
      }
      ++pos;
    }
  };
  auto next = [&](const MeshElement& e, std::size_t r, const MeshProperty& p) -> Token {
    skip_space();
    // Named at the file's last line: past a final line feed there is none.
    if (pos >= n)
      bad_line(n > 0 && bytes[n - 1] == '\n' ? line - 1 : line,
               "truncated data: end of file where " + where(e, r, p) + " was expected");
    const std::size_t b = pos;
    while (pos < n && bytes[pos] != ' ' && bytes[pos] != '\t' && bytes[pos] != '\r' && bytes[pos] != '\n') ++pos;
    return {bytes.substr(b, pos - b), line};
  };
  // Parses `t` as `type` into dst; returns the value as double.
  auto parse = [&](Token t, ScalarType type, std::byte* dst, const MeshElement& e, std::size_t r,
                   const MeshProperty& p) -> double {
    auto bad = [&](const char* what) {
      bad_line(t.line, where(e, r, p) + ": " + what + " " + quote_token(t.text));
    };
    const auto real = [&](auto& v) {
      const RealText read = parse_real(t.text, v);
      if (read == RealText::out_of_range) bad(type == ScalarType::float32 ? "value out of range for float:"
                                                                           : "value out of range for double:");
      if (read != RealText::ok) bad("expected a number, found");
      std::memcpy(dst, &v, sizeof v);
      return static_cast<double>(v);
    };
    if (type == ScalarType::float32) {
      float f = 0;
      return real(f);
    }
    if (type == ScalarType::float64) {
      double d = 0;
      return real(d);
    }
    std::string_view s = t.text;
    if (s.size() > 1 && s[0] == '+' && s[1] != '-') s.remove_prefix(1);  // "+-1" stays not an integer
    const char* b = s.data();
    const char* end = b + s.size();
    long long v;
    auto res = std::from_chars(b, end, v);
    if (res.ec != std::errc() || res.ptr != end) bad("expected an integer, found");
    double lo = 0, hi = 0;
    switch (type) {
      case ScalarType::int8: lo = -128, hi = 127; break;
      case ScalarType::uint8: lo = 0, hi = 255; break;
      case ScalarType::int16: lo = -32768, hi = 32767; break;
      case ScalarType::uint16: lo = 0, hi = 65535; break;
      case ScalarType::int32: lo = -2147483648.0, hi = 2147483647.0; break;
      case ScalarType::uint32: lo = 0, hi = 4294967295.0; break;
      default: break;
    }
    if (static_cast<double>(v) < lo || static_cast<double>(v) > hi) {
      bad_line(t.line, where(e, r, p) + ": " + quote_token(t.text) + " out of range for " + std::string(type_name(type)));
    }
    store_scalar(type, dst, static_cast<double>(v));
    return static_cast<double>(v);
  };

  for (std::size_t ei = 0; ei < mesh.elements.size(); ++ei) {
    MeshElement& e = mesh.elements[ei];
    if (e.properties.empty()) continue;
    const std::size_t values = e.properties.size();
    // Each value takes at least one character and one separator (the last
    // value of the file may lack its separator, hence the + 1).
    start_element(e, (n - pos + 1) / (2 * values), std::to_string(values) + " values");
    for (std::size_t r = 0; r < e.count; ++r) {
      // Ascii PLY has one row per line: a row short of values (which would
      // take the next line's first) or a line with more values than its row
      // is named at its own line, not where the misalignment would surface.
      std::size_t row_line = 0;
      const auto on_row_line = [&](const Token& t, const auto& before) {
        if (row_line == 0) {
          row_line = t.line;
        } else if (t.line != row_line) {
          bad_line(row_line, "element " + quote_token(e.name) + " row " + std::to_string(r) + " ends " + before() +
                                 " (ascii PLY has one row per line)");
        }
      };
      for (std::size_t pi = 0; pi < values; ++pi) {
        MeshProperty& p = e.properties[pi];
        const Check c = checks[ei][pi];
        const auto before_property = [&] { return "before its property " + quote_token(p.name); };
        if (!p.is_list) {
          const Token t = next(e, r, p);
          on_row_line(t, before_property);
          const double v = parse(t, p.type, p.data.data() + r * size_of(p.type), e, r, p);
          if (c != Check::none) check_value(c, e, r, p, v, [&](const std::string& w) { bad_line(t.line, w); });
          continue;
        }
        const Token ct = next(e, r, p);
        on_row_line(ct, before_property);
        std::byte cb[8];
        const double count = parse(ct, p.count_type, cb, e, r, p);
        if (count < 0) bad_line(ct.line, where(e, r, p) + ": negative list count " + quote_token(ct.text));
        const std::size_t items = static_cast<std::size_t>(count);
        if (items > (n - pos) / 2) {
          bad_line(ct.line, "truncated data: " + where(e, r, p) + " lists " + std::to_string(items) +
                                " items, but only " + std::to_string(n - pos) + " bytes remain");
        }
        const std::size_t s = size_of(p.type);
        for (std::size_t k = 0; k < items; ++k) {
          const Token t = next(e, r, p);
          on_row_line(t, [&] {
            return "after " + std::to_string(k) + " of the " + std::to_string(items) + " items of its list " +
                   quote_token(p.name);
          });
          const std::size_t old = p.data.size();
          p.data.resize(old + s);
          const double v = parse(t, p.type, p.data.data() + old, e, r, p);
          if (c != Check::none) check_value(c, e, r, p, v, [&](const std::string& w) { bad_line(t.line, w); });
        }
        p.offsets.push_back(p.offsets.back() + items);
      }
      if (r == 0) e.ascii_trailing_space = pos < n && (bytes[pos] == ' ' || bytes[pos] == '\t');
      bool lone_cr = false;  // before anything but a line feed
      while (pos < n && (bytes[pos] == ' ' || bytes[pos] == '\t' || bytes[pos] == '\r')) lone_cr |= bytes[pos++] == '\r';
      if (pos < n && bytes[pos] != '\n') {
        std::size_t end = pos;
        while (end < n && bytes[end] != ' ' && bytes[end] != '\t' && bytes[end] != '\r' && bytes[end] != '\n') ++end;
        bad_line(row_line, "element " + quote_token(e.name) + " row " + std::to_string(r) + " has more values than its " +
                               std::to_string(values) + (values == 1 ? " property: " : " properties: ") +
                               quote_token(bytes.substr(pos, end - pos)) + " (ascii PLY has one row per line" +
                               (lone_cr ? "; a carriage return without a line feed ends none" : "") + ")");
      }
    }
  }
  skip_space();
  if (pos != n) bad_line(line, "unexpected data after the last element");
}

}  // namespace

Mesh read_ply(std::string_view bytes, std::string_view name) {
  Reader rd{bytes, name, {}, PlyEncoding::ascii, 0, 1, {}, 0};
  rd.mesh.source_name = std::string(name);
  rd.mesh.source_format = MeshFormat::ply;
  rd.parse_header();
  if (rd.encoding == PlyEncoding::ascii) {
    rd.read_ascii();
  } else {
    rd.read_binary();
  }
  return std::move(rd.mesh);
}

}  // namespace normpack::mesh_detail
