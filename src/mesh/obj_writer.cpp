// OBJ writer: v [r g b], vt, vn, f with v/vt/vn corners (1-based).
#include <algorithm>
#include <initializer_list>
#include <ostream>

#include "mesh/mesh_internal.hpp"

namespace normpack {
namespace {

using mesh_detail::append_float;
using mesh_detail::append_integer;

void append_row(std::string& out, const char* key, const MeshElement& e, std::size_t r,
                std::initializer_list<const MeshProperty*> props) {
  out += key;
  for (const MeshProperty* p : props) {
    out += ' ';
    if (is_integer(p->type)) {
      append_integer(out, static_cast<long long>(p->value(r)));
    } else {
      append_float(out, p->value(r), p->type == ScalarType::float32);
    }
  }
  (void)e;
  out += '\n';
}

// Whether "vertex" has the colours OBJ takes (scalar red green blue).
bool obj_colours(const MeshElement& v) {
  const MeshProperty* r = v.find("red");
  const MeshProperty* g = v.find("green");
  const MeshProperty* b = v.find("blue");
  return r && g && b && !r->is_list && !g->is_list && !b->is_list;
}

// Whether "texcoord" holds scalar u v, the texture coordinates OBJ takes
// (list-typed ones it has no place for, like any other property).
bool obj_texcoords(const Mesh& mesh) {
  const MeshElement* t = mesh.find("texcoord");
  const MeshProperty* u = t ? t->find("u") : nullptr;
  const MeshProperty* v = t ? t->find("v") : nullptr;
  return u && v && !u->is_list && !v->is_list;
}

}  // namespace

void write_obj(const Mesh& mesh, std::ostream& os) {
  mesh_detail::check_consistent(mesh);
  std::string out;
  const std::string what = "cannot write " + (mesh.source_name.empty() ? std::string("mesh") : mesh.source_name) +
                           " as OBJ: ";
  for (const auto& c : mesh.comments) {
    if (c.text.find('\n') != std::string::npos) throw std::invalid_argument(what + "a comment holds a line break");
    out += "#" + c.text + "\n";
  }
  const MeshElement* v = mesh.find("vertex");
  const std::size_t nv = v ? v->count : 0;
  if (v) {
    const MeshProperty* x = v->find("x");
    const MeshProperty* y = v->find("y");
    const MeshProperty* z = v->find("z");
    if (!x || !y || !z) throw std::invalid_argument(what + "the vertices have no x, y and z");
    // An OBJ vertex is one point: a PLY list of coordinates has no OBJ form.
    for (const MeshProperty* p : {x, y, z}) {
      if (p->is_list) throw std::invalid_argument(what + "vertex property '" + p->name + "' is a list, not a number");
    }
    if (obj_colours(*v)) {
      const MeshProperty *r = v->find("red"), *g = v->find("green"), *b = v->find("blue");
      for (std::size_t i = 0; i < nv; ++i) append_row(out, "v", *v, i, {x, y, z, r, g, b});
    } else {
      for (std::size_t i = 0; i < nv; ++i) append_row(out, "v", *v, i, {x, y, z});
    }
  }
  const MeshElement* t = mesh.find("texcoord");
  const bool has_tex = obj_texcoords(mesh);
  if (has_tex) {
    const MeshProperty *u = t->find("u"), *tv = t->find("v");
    for (std::size_t i = 0; i < t->count; ++i) append_row(out, "vt", *t, i, {u, tv});
  }
  const MeshElement* n = mesh.normal_element();
  const bool per_vertex = n && n->name == "vertex";
  if (n) {
    const MeshProperty* nx = n->find("nx");
    const MeshProperty* ny = n->find("ny");
    const MeshProperty* nz = n->find("nz");
    for (std::size_t i = 0; i < n->count; ++i) append_row(out, "vn", *n, i, {nx, ny, nz});
  }

  // Corner text: v, v/t, v//n or v/t/n (1-based); -1 means absent.
  auto corner = [&](long long vi, long long ti, long long ni) {
    append_integer(out, vi + 1);
    if (ti < 0 && ni < 0) return;
    out += '/';
    if (ti >= 0) append_integer(out, ti + 1);
    if (ni >= 0) {
      out += '/';
      append_integer(out, ni + 1);
    }
  };
  if (const MeshElement* f = mesh.find("face")) {
    const MeshProperty* vi = f->find("vertex_indices");
    if (!vi) vi = f->find("vertex_index");
    const MeshProperty* ni = f->find("normal_indices");
    const MeshProperty* ti = f->find("texcoord_indices");
    if (vi && vi->is_list) {
      for (std::size_t r = 0; r < f->count; ++r) {
        const std::size_t k = vi->list_size(r);
        // A corner field must be present on every corner of a face or none.
        bool with_n = n != nullptr, with_t = has_tex && ti && ti->is_list && ti->list_size(r) == k;
        if (!per_vertex) with_n = with_n && ni && ni->is_list && ni->list_size(r) == k;
        for (std::size_t c = 0; c < k; ++c) {
          if (!per_vertex && with_n) with_n = ni->item(r, c) >= 0 && ni->item(r, c) < static_cast<double>(n->count);
          if (with_t) with_t = ti->item(r, c) >= 0 && ti->item(r, c) < static_cast<double>(t->count);
        }
        out += 'f';
        for (std::size_t c = 0; c < k; ++c) {
          out += ' ';
          const auto a = static_cast<long long>(vi->item(r, c));
          const long long nn = !with_n ? -1 : per_vertex ? a : static_cast<long long>(ni->item(r, c));
          corner(a, with_t ? static_cast<long long>(ti->item(r, c)) : -1, nn);
        }
        out += '\n';
      }
    }
  }
  if (mesh.find("tristrips")) {
    Mesh strips_only;
    strips_only.source_name = mesh.source_name;
    if (v) strips_only.elements.push_back(MeshElement{v->name, v->count, {}, false});
    strips_only.elements.push_back(*mesh.find("tristrips"));
    const MeshTriangles tri = strips_only.triangles();
    for (const auto& tr : tri.vertices) {
      out += 'f';
      for (std::uint32_t c : tr) {
        out += ' ';
        corner(c, -1, per_vertex ? static_cast<long long>(c) : -1);
      }
      out += '\n';
    }
  }
  os.write(out.data(), static_cast<std::streamsize>(out.size()));
}

std::vector<std::string> obj_omissions(const Mesh& mesh) {
  std::vector<std::string> out;
  const MeshElement* n = mesh.normal_element();
  const bool has_tex = obj_texcoords(mesh);
  for (const MeshElement& e : mesh.elements) {
    // The properties write_obj reads from each element it writes.
    std::vector<std::string> kept;
    if (e.name == "vertex") {
      kept = {"x", "y", "z"};
      if (obj_colours(e)) kept.insert(kept.end(), {"red", "green", "blue"});
    } else if (e.name == "texcoord") {
      if (has_tex) kept = {"u", "v"};
    } else if (e.name == "face") {
      kept = {e.find("vertex_indices") ? "vertex_indices" : "vertex_index", "normal_indices"};
      if (has_tex) kept.push_back("texcoord_indices");
    } else if (e.name == "tristrips") {
      kept = {"vertex_indices"};
    } else if (&e != n) {
      out.push_back(e.name);
      continue;
    }
    if (&e == n) kept.insert(kept.end(), {"nx", "ny", "nz"});
    for (const MeshProperty& p : e.properties)
      if (std::find(kept.begin(), kept.end(), p.name) == kept.end()) out.push_back(e.name + "." + p.name);
  }
  return out;
}

}  // namespace normpack
