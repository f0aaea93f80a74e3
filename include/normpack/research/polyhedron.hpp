// Base polyhedra: unit vertices and counter-clockwise triangles.
//
// Griffith, Koutek and Post, "Fast Normal Vector Compression with Bounded
// Error" (SGP 2007), section 3: a convex triangulated polyhedron P with
// vertices on the unit sphere quantizes a normal to a vertex, and the worst
// error is eps_max(P), the largest angle between a face's unit normal (the
// circumcentre of its spherical triangle) and the face's vertices
// (bounds.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "normpack/vec3.hpp"

namespace normpack {

using Triangle = std::array<std::uint32_t, 3>;

struct Polyhedron {
  std::string name;
  std::vector<Vec3> vertices;    // unit length
  std::vector<Triangle> faces;   // counter-clockwise seen from outside
};

// Builds a triangulated polyhedron from planar polygons (vertex index loops in
// either orientation). Polygons with more than three vertices are split into
// a fan around their centroid, and the centroid becomes a new vertex (the
// paper's Figure 2). Then every vertex is projected onto the unit sphere and
// every triangle is oriented counter-clockwise seen from outside (the origin
// must be inside). Throws std::invalid_argument on degenerate input.
Polyhedron triangulate_polygons(std::string name, const std::vector<Vec3>& points,
                                const std::vector<std::vector<std::uint32_t>>& polygons);

// Unit normal of face f's plane, pointing outward.
Vec3 face_normal(const Polyhedron& p, std::size_t face);
Vec3 face_normal(Vec3 a, Vec3 b, Vec3 c);

// Circumradius (radians) of the spherical triangle abc: the angle between its
// plane's normal and its vertices (the largest of the three, which are equal
// in exact arithmetic). Complexity O(1).
double spherical_circumradius(Vec3 a, Vec3 b, Vec3 c);

// Largest spherical_circumradius of any face (radians). For a convex P this
// is its error bound eps_max(P) (Theorems 1 and 2: error_bound in
// bounds.hpp). Exact up to double rounding. O(F).
double max_spherical_circumradius(const Polyhedron& p);

// Largest angle (radians) of any spherical triangle of P's faces: the
// paper's practical test for criteria 4 and 5 (at most 90 degrees).
double max_spherical_angle(const Polyhedron& p);

// Largest planar angle (radians) of any face.
double max_planar_angle(const Polyhedron& p);

// Topological and geometric sanity: unit vertices, every face
// non-degenerate and facing outward, every edge shared by exactly two faces
// in opposite directions, Euler's relation V = F/2 + 2. Returns a message
// naming the first problem, or nullopt when the polyhedron is sound.
std::optional<std::string> validate(const Polyhedron& p);

}  // namespace normpack
