// What the offline render (`normpack render`) and the browser viewer
// (`normpack view`) draw alike: the camera framed on a mesh, the GLSL ES
// 3.00 programs that shade it (one source for both, so that a browser's
// picture can be compared with the offline one), and the colour ramp of the
// angular-difference maps. No OpenGL here: the viewer page needs none.
//
// Thread safety: pure functions and constants; thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "normpack/gpu.hpp"
#include "normpack/vec3.hpp"

namespace normpack::render {

// What the fragment shader outputs (its uniform scene_mode).
enum class ShadeMode : int {
  original = 0,    // shaded with the original (float) normals
  decoded = 1,     // shaded with the normals decoded from their codes in the vertex shader
  difference = 2,  // the angle between the two, through the colour ramp, 0 to scene_scale_deg
  angle = 3,       // the same angle as a 24-bit fixed-point number of degrees / kAngleScaleDeg in R, G, B
};
// The full scale of ShadeMode::angle: 180 degrees in 2^24 steps of 1.07e-5 degrees.
constexpr double kAngleScaleDeg = 180.0;
// The angle of a pixel of ShadeMode::angle, degrees.
double unpack_angle_deg(const std::uint8_t* rgba);

// The mesh's bounding sphere (the box's centre; the farthest vertex from
// it) and the camera's view of it.
struct Framing {
  std::array<double, 3> centre{};
  double radius = 1;
};
Framing frame(std::span<const Vec3> positions);  // O(n); a unit sphere at the origin for no positions

struct View {
  double azimuth_deg = 0;     // about +y, from +z towards +x
  double elevation_deg = 15;  // above the xz plane
  double zoom = 1;            // > 1 nearer
};
constexpr double kFieldOfViewDeg = 30;  // vertical

// Column-major 4x4 perspective-times-view matrix of a square (aspect 1)
// image in which the framed sphere just fits at zoom 1, and the eye's
// position. The viewer page repeats this arithmetic in JavaScript's doubles
// (viewer_html.cpp), so both give the same floats.
struct Camera {
  std::array<float, 16> view_projection{};
  std::array<float, 3> eye{};
};
Camera camera(const Framing& f, const View& v, double aspect = 1.0);

// The vertex shader: `decoder`'s GLSL ES 3.00 source (version line, prelude,
// constants, normpack_decode) followed by the scene's main, which decodes
// attribute 2 (the code) and passes it beside attribute 1 (the original
// normal). Attribute 0 is the position.
std::string vertex_shader(const gpu::ShaderDecoder& decoder);
// The scene's vertex main alone (after a decoder's source).
std::string vertex_main();
// The fragment shader of every ShadeMode: a glossy material (strong
// Blinn-Phong highlight) reflecting a procedural studio environment.
std::string fragment_shader();

// The colour ramp of the difference maps at t in [0, 1] (clamped), as the
// fragment shader computes it, 8 bits a channel.
std::array<std::uint8_t, 3> ramp(double t);

// The top of a difference map's scale for a bound (degrees): the least of
// 1, 2, 2.5 and 5 times a power of ten that is at least `bound_deg`; 1 for
// a bound that is not positive.
double nice_scale(double bound_deg);
// The top of a codec's difference map, render's and view's alike: the nice
// scale of its bound plus the shader's allowance.
inline double difference_scale(double bound_deg, double gpu_allowance_deg) {
  return nice_scale(bound_deg + gpu_allowance_deg);
}

}  // namespace normpack::render
