// The catalogue of named base polyhedra: Platonic, Archimedean and Catalan
// solids (non-triangular faces split through their projected centroids) and
// the convex hulls of spherical coverings.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "normpack/research/polyhedron.hpp"

namespace normpack {

struct CatalogueEntry {
  std::string name;    // stable command-line name, e.g. "disdyakis-triacontahedron"
  std::string family;  // "platonic", "archimedean", "catalan", "covering"
};

// Every catalogue entry, in a fixed order (families, then increasing size).
const std::vector<CatalogueEntry>& catalogue();

// Builds the named polyhedron. Throws std::invalid_argument naming the
// unknown name and listing the valid ones. Thread-safe; O(V log V).
Polyhedron make_polyhedron(std::string_view name);

// A polyhedron from a text file of unit vectors ("x y z" a line; '#' starts a
// comment): their triangulated convex hull. Throws std::invalid_argument
// naming the file and line of the first bad point (not three numbers, not
// unit length within 1e-9, not finite, duplicate or not in convex position).
Polyhedron polyhedron_from_points_file(const std::string& path);

// The same for points already in memory; `source` names them in messages.
Polyhedron polyhedron_from_points_text(std::string name, std::string_view text,
                                       const std::string& source);

}  // namespace normpack
