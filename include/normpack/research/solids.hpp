// The Platonic, Archimedean and Catalan solids as base polyhedra.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "normpack/research/polyhedron.hpp"

namespace normpack {

std::vector<std::string> platonic_names();     // 5
std::vector<std::string> archimedean_names();  // 13
std::vector<std::string> catalan_names();      // 13, each the dual of the Archimedean solid at the same index

// The named solid, its non-triangular faces split through their projected
// centroids and (for the Catalan solids, whose vertices lie on several
// spheres) every vertex projected onto the unit sphere. nullopt for an
// unknown name.
std::optional<Polyhedron> make_solid(std::string_view name);

// The number of vertices of each face of the solid before triangulation
// (empty for an unknown name); for tests and the catalogue listing.
std::vector<std::size_t> solid_polygon_sizes(std::string_view name);

}  // namespace normpack
