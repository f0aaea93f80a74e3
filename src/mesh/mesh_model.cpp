// The mesh model: typed columns, accessors, normals replacement, faces as
// triangles, and the number formatting shared by the writers.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "mesh/mesh_internal.hpp"
#include "util/huge_pages.hpp"

namespace normpack {
namespace {

std::string compose(const std::string& file, std::size_t line, std::optional<std::size_t> offset,
                    const std::string& what) {
  std::string s = file.empty() ? std::string("<memory>") : file;
  if (line > 0) {
    s += ':' + std::to_string(line) + ": ";
  } else if (offset) {
    s += ": byte " + std::to_string(*offset) + ": ";
  } else {
    s += ": ";
  }
  return s + what;
}

template <class T>
T load_as(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <class T>
void store_as(std::byte* p, double v) {
  T t;
  if constexpr (std::is_integral_v<T>) {
    if (!(v >= static_cast<double>(std::numeric_limits<T>::min()) &&
          v <= static_cast<double>(std::numeric_limits<T>::max()))) {
      throw std::invalid_argument("mesh: value " + std::to_string(v) + " does not fit the property type");
    }
  }
  t = static_cast<T>(v);
  std::memcpy(p, &t, sizeof t);
}

}  // namespace

MeshError::MeshError(std::string file, std::size_t line, std::optional<std::size_t> byte_offset,
                     std::string what)
    : std::invalid_argument(compose(file, line, byte_offset, what)),
      file_(std::move(file)),
      line_(line),
      offset_(byte_offset),
      reason_(std::move(what)) {}

std::size_t size_of(ScalarType type) {
  switch (type) {
    case ScalarType::int8:
    case ScalarType::uint8: return 1;
    case ScalarType::int16:
    case ScalarType::uint16: return 2;
    case ScalarType::int32:
    case ScalarType::uint32:
    case ScalarType::float32: return 4;
    case ScalarType::float64: return 8;
  }
  return 0;
}

bool is_integer(ScalarType type) { return type != ScalarType::float32 && type != ScalarType::float64; }

std::string_view type_name(ScalarType type) {
  switch (type) {
    case ScalarType::int8: return "char";
    case ScalarType::uint8: return "uchar";
    case ScalarType::int16: return "short";
    case ScalarType::uint16: return "ushort";
    case ScalarType::int32: return "int";
    case ScalarType::uint32: return "uint";
    case ScalarType::float32: return "float";
    case ScalarType::float64: return "double";
  }
  return "?";
}

std::optional<ScalarType> parse_scalar_type(std::string_view n) {
  if (n == "char" || n == "int8") return ScalarType::int8;
  if (n == "uchar" || n == "uint8") return ScalarType::uint8;
  if (n == "short" || n == "int16") return ScalarType::int16;
  if (n == "ushort" || n == "uint16") return ScalarType::uint16;
  if (n == "int" || n == "int32") return ScalarType::int32;
  if (n == "uint" || n == "uint32") return ScalarType::uint32;
  if (n == "float" || n == "float32") return ScalarType::float32;
  if (n == "double" || n == "float64") return ScalarType::float64;
  return std::nullopt;
}

// ---- MeshProperty ------------------------------------------------------------

std::size_t MeshProperty::rows() const {
  if (is_list) return offsets.empty() ? 0 : offsets.size() - 1;
  return data.size() / size_of(type);
}

double MeshProperty::value(std::size_t r) const {
  return mesh_detail::load_scalar(type, data.data() + r * size_of(type));
}

void MeshProperty::set_value(std::size_t r, double v) {
  mesh_detail::store_scalar(type, data.data() + r * size_of(type), v);
}

std::size_t MeshProperty::list_size(std::size_t r) const { return offsets[r + 1] - offsets[r]; }

double MeshProperty::item(std::size_t r, std::size_t k) const {
  return mesh_detail::load_scalar(type, data.data() + (offsets[r] + k) * size_of(type));
}

MeshProperty* MeshElement::find(std::string_view property) {
  for (auto& p : properties) {
    if (p.name == property) return &p;
  }
  return nullptr;
}
const MeshProperty* MeshElement::find(std::string_view property) const {
  return const_cast<MeshElement*>(this)->find(property);
}

// ---- Mesh --------------------------------------------------------------------

MeshElement* Mesh::find(std::string_view element) {
  for (auto& e : elements) {
    if (e.name == element) return &e;
  }
  return nullptr;
}
const MeshElement* Mesh::find(std::string_view element) const {
  return const_cast<Mesh*>(this)->find(element);
}

std::size_t Mesh::vertex_count() const {
  const MeshElement* v = find("vertex");
  return v ? v->count : 0;
}

std::vector<Vec3> Mesh::positions() const {
  const MeshElement* v = find("vertex");
  const MeshProperty* x = v ? v->find("x") : nullptr;
  const MeshProperty* y = v ? v->find("y") : nullptr;
  const MeshProperty* z = v ? v->find("z") : nullptr;
  if (!x || !y || !z || x->is_list || y->is_list || z->is_list) {
    throw std::invalid_argument("mesh " + source_name + ": no vertex x, y and z");
  }
  std::vector<Vec3> out(v->count);
  for (std::size_t i = 0; i < v->count; ++i) out[i] = {x->value(i), y->value(i), z->value(i)};
  return out;
}

namespace {

// Normals are three scalar float32 or float64 properties: the .npk format
// stores them so (docs/format.md), and codes decode to floats.
bool holds_normals(const MeshElement& e) {
  for (const char* n : {"nx", "ny", "nz"}) {
    const MeshProperty* p = e.find(n);
    if (!p || p->is_list || is_integer(p->type)) return false;
  }
  return true;
}

}  // namespace

std::string Mesh::unusable_normals() const {
  const MeshElement* v = find("vertex");
  if (!v || has_normals()) return {};
  std::string found;
  for (const MeshProperty& p : v->properties) {
    if (p.name != "nx" && p.name != "ny" && p.name != "nz") continue;
    found.append(found.empty() ? "" : ", ").append(p.name).append(" ");
    found.append(p.is_list ? "list of " : "").append(type_name(p.type));
  }
  if (found.empty()) return {};
  return "vertex normals must be scalar nx, ny and nz of type float or double; this mesh has " + found;
}

const MeshElement* Mesh::normal_element() const {
  if (const MeshElement* v = find("vertex"); v && holds_normals(*v)) return v;
  if (const MeshElement* n = find("normal"); n && holds_normals(*n)) return n;
  return nullptr;
}

bool Mesh::has_normals() const { return normal_element() != nullptr; }

std::vector<Float3> Mesh::normals() const {
  const MeshElement* e = normal_element();
  if (!e) return {};
  const MeshProperty* nx = e->find("nx");
  const MeshProperty* ny = e->find("ny");
  const MeshProperty* nz = e->find("nz");
  std::vector<Float3> out = util::huge_vector<Float3>(e->count);
  for (std::size_t i = 0; i < e->count; ++i) {
    out[i] = {static_cast<float>(nx->value(i)), static_cast<float>(ny->value(i)),
              static_cast<float>(nz->value(i))};
  }
  return out;
}

void Mesh::set_normals(std::span<const Float3> normals) {
  MeshElement* e = const_cast<MeshElement*>(normal_element());
  if (!e) {
    e = find("vertex");
    if (!e) throw std::invalid_argument("mesh " + source_name + ": set_normals on a mesh without vertices");
  }
  if (normals.size() != e->count) {
    throw std::invalid_argument("mesh " + source_name + ": set_normals got " +
                                std::to_string(normals.size()) + " normals for " +
                                std::to_string(e->count) + " " + e->name + " rows");
  }
  const char* names[3] = {"nx", "ny", "nz"};
  MeshProperty* p[3];
  for (int c = 0; c < 3; ++c) {
    p[c] = e->find(names[c]);
    if (p[c] && p[c]->is_list) {
      throw std::invalid_argument("mesh " + source_name + ": " + names[c] + " is a list");
    }
    if (!p[c]) {
      e->properties.push_back(mesh_detail::make_scalar(names[c], ScalarType::float32));
      p[c] = &e->properties.back();
      util::reserve_huge(p[c]->data, e->count * 4);
      p[c]->data.resize(e->count * 4);
      for (int d = 0; d < c; ++d) p[d] = e->find(names[d]);  // push_back may move them
    }
  }
  for (int c = 0; c < 3; ++c) {
    if (is_integer(p[c]->type)) {  // integer-coded normals become float32
      p[c]->type = ScalarType::float32;
      p[c]->type_spelling.clear();
      p[c]->data.assign(e->count * 4, std::byte{0});
    }
  }
  for (int c = 0; c < 3; ++c) {
    MeshProperty& q = *p[c];
    const auto component = [&](std::size_t i) { return c == 0 ? normals[i].x : c == 1 ? normals[i].y : normals[i].z; };
    if (q.type == ScalarType::float32) {  // the common case, without the conversion through double
      for (std::size_t i = 0; i < e->count; ++i) {
        const float v = component(i);
        std::memcpy(q.data.data() + 4 * i, &v, 4);
      }
    } else {
      for (std::size_t i = 0; i < e->count; ++i) q.set_value(i, component(i));
    }
  }
}

MeshTriangles Mesh::triangles() const {
  MeshTriangles t;
  const std::size_t vcount = vertex_count();
  const MeshElement* nel = normal_element();
  const bool per_corner = nel && nel->name != "vertex";
  const std::size_t ncount = nel ? nel->count : 0;
  auto vertex_at = [&](double v) {
    if (!(v >= 0 && v < static_cast<double>(vcount))) {
      throw std::invalid_argument("mesh " + source_name + ": face index " + std::to_string(v) +
                                  " out of range");
    }
    return static_cast<std::uint32_t>(v);
  };
  if (const MeshElement* f = find("face")) {
    const MeshProperty* vi = f->find("vertex_indices");
    if (!vi) vi = f->find("vertex_index");
    const MeshProperty* ni = per_corner ? f->find("normal_indices") : nullptr;
    if (ni && !ni->is_list) ni = nullptr;
    if (vi && vi->is_list) {
      for (std::size_t r = 0; r < f->count; ++r) {
        const std::size_t n = vi->list_size(r);
        if (n < 3) {
          ++t.faces_dropped;
          continue;
        }
        if (n > 3) ++t.polygons_fanned;
        const bool has_n = ni && ni->list_size(r) == n;
        auto normal_at = [&](std::size_t k) {
          if (!has_n) return MeshTriangles::kNone;
          const double v = ni->item(r, k);
          return v >= 0 && v < static_cast<double>(ncount) ? static_cast<std::uint32_t>(v)
                                                           : MeshTriangles::kNone;
        };
        const std::uint32_t a = vertex_at(vi->item(r, 0));
        for (std::size_t k = 1; k + 1 < n; ++k) {
          t.vertices.push_back({a, vertex_at(vi->item(r, k)), vertex_at(vi->item(r, k + 1))});
          if (per_corner) t.normals.push_back({normal_at(0), normal_at(k), normal_at(k + 1)});
        }
      }
    }
  }
  if (const MeshElement* s = find("tristrips")) {
    const MeshProperty* vi = s->find("vertex_indices");
    if (vi && vi->is_list) {
      for (std::size_t r = 0; r < s->count; ++r) {
        const std::size_t n = vi->list_size(r);
        std::size_t run = 0;  // corners since the last restart
        std::uint32_t prev[2] = {0, 0};
        for (std::size_t k = 0; k < n; ++k) {
          const double v = vi->item(r, k);
          if (v == -1) {
            run = 0;
            continue;
          }
          const std::uint32_t c = vertex_at(v);
          if (run >= 2) {
            if (run % 2 == 0) {
              t.vertices.push_back({prev[0], prev[1], c});
            } else {
              t.vertices.push_back({prev[1], prev[0], c});
            }
            if (per_corner) t.normals.push_back({MeshTriangles::kNone, MeshTriangles::kNone, MeshTriangles::kNone});
            ++t.strip_triangles;
          }
          prev[0] = prev[1];
          prev[1] = c;
          ++run;
        }
      }
    }
  }
  return t;
}

// ---- shared helpers ----------------------------------------------------------

namespace mesh_detail {

void fail_at_line(std::string_view file, std::size_t line, const std::string& what) {
  throw MeshError(std::string(file), line, std::nullopt, what);
}
void fail_at_byte(std::string_view file, std::size_t offset, const std::string& what) {
  throw MeshError(std::string(file), 0, offset, what);
}
void fail(std::string_view file, const std::string& what) {
  throw MeshError(std::string(file), 0, std::nullopt, what);
}

double load_scalar(ScalarType type, const std::byte* p) {
  switch (type) {
    case ScalarType::int8: return load_as<std::int8_t>(p);
    case ScalarType::uint8: return load_as<std::uint8_t>(p);
    case ScalarType::int16: return load_as<std::int16_t>(p);
    case ScalarType::uint16: return load_as<std::uint16_t>(p);
    case ScalarType::int32: return load_as<std::int32_t>(p);
    case ScalarType::uint32: return load_as<std::uint32_t>(p);
    case ScalarType::float32: return load_as<float>(p);
    case ScalarType::float64: return load_as<double>(p);
  }
  return 0;
}

void store_scalar(ScalarType type, std::byte* p, double v) {
  switch (type) {
    case ScalarType::int8: return store_as<std::int8_t>(p, v);
    case ScalarType::uint8: return store_as<std::uint8_t>(p, v);
    case ScalarType::int16: return store_as<std::int16_t>(p, v);
    case ScalarType::uint16: return store_as<std::uint16_t>(p, v);
    case ScalarType::int32: return store_as<std::int32_t>(p, v);
    case ScalarType::uint32: return store_as<std::uint32_t>(p, v);
    case ScalarType::float32: return store_as<float>(p, v);
    case ScalarType::float64: return store_as<double>(p, v);
  }
}

namespace {

template <class T>
void append_float_typed(std::string& out, T v) {
  char buf[64];
  if (!std::isfinite(v)) {
    // The sign of a NaN reads back ("-nan"); its payload has no portable text.
    out += std::signbit(v) ? "-" : "";
    out += std::isnan(v) ? "nan" : "inf";
    return;
  }
  // Shortest round-trip digits, then "%.Pg" with P = max(digits, 6): the
  // same text a "%g" writer gives for data of up to 6 significant digits.
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  int digits = 0;
  for (char* c = buf; c < r.ptr && *c != 'e'; ++c) digits += (*c >= '0' && *c <= '9');
  r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, std::max(digits, 6));
  out.append(buf, r.ptr);
}

}  // namespace

void append_float(std::string& out, double v, bool as_float32) {
  if (as_float32) {
    append_float_typed(out, static_cast<float>(v));
  } else {
    append_float_typed(out, v);
  }
}

void append_integer(std::string& out, long long v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_scalar_text(std::string& out, ScalarType type, const std::byte* p) {
  switch (type) {
    case ScalarType::float32: return append_float_typed(out, load_as<float>(p));
    case ScalarType::float64: return append_float_typed(out, load_as<double>(p));
    default: return append_integer(out, static_cast<long long>(load_scalar(type, p)));
  }
}

const MeshProperty* find_property(const MeshElement& e, std::string_view name) { return e.find(name); }

MeshProperty make_scalar(std::string name, ScalarType type) {
  MeshProperty p;
  p.name = std::move(name);
  p.type = type;
  return p;
}

MeshProperty make_list(std::string name, ScalarType count_type, ScalarType type) {
  MeshProperty p;
  p.name = std::move(name);
  p.type = type;
  p.is_list = true;
  p.count_type = count_type;
  p.offsets.push_back(0);
  return p;
}

void check_consistent(const Mesh& mesh) {
  for (const auto& e : mesh.elements) {
    for (const auto& p : e.properties) {
      const std::size_t item = size_of(p.type);
      bool ok;
      if (p.is_list) {
        ok = p.offsets.size() == e.count + 1 && p.offsets.front() == 0 &&
             std::is_sorted(p.offsets.begin(), p.offsets.end()) &&
             p.data.size() == p.offsets.back() * item && is_integer(p.count_type);
      } else {
        ok = p.data.size() == e.count * item;
      }
      if (!ok) {
        throw std::invalid_argument("mesh " + mesh.source_name + ": property " + e.name + "." +
                                    p.name + " does not match the element's " +
                                    std::to_string(e.count) + " rows");
      }
    }
  }
}

}  // namespace mesh_detail
}  // namespace normpack
