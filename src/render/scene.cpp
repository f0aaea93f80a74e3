#include "render/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace normpack::render {

namespace {

// The ramp's stops, from black-blue through teal and yellow to white-red:
// dark at zero so that the error stands out, its brightness rising all the
// way so that it reads in grey too.
constexpr std::array<std::array<double, 3>, 6> kRamp = {{
    {0.02, 0.02, 0.10},
    {0.15, 0.10, 0.45},
    {0.05, 0.45, 0.60},
    {0.35, 0.75, 0.35},
    {0.95, 0.85, 0.20},
    {1.00, 0.98, 0.85},
}};

std::string glsl_float(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", v);
  return text;
}

}  // namespace

double unpack_angle_deg(const std::uint8_t* rgba) {
  const std::uint32_t u = (std::uint32_t{rgba[0]} << 16) | (std::uint32_t{rgba[1]} << 8) | rgba[2];
  return kAngleScaleDeg * u / 16777215.0;
}

Framing frame(std::span<const Vec3> positions) {
  Framing f;
  if (positions.empty()) return f;
  Vec3 lo = positions[0], hi = positions[0];
  for (const Vec3& p : positions) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  f.centre = {(lo.x + hi.x) / 2, (lo.y + hi.y) / 2, (lo.z + hi.z) / 2};
  double r2 = 0;
  for (const Vec3& p : positions) {
    const double dx = p.x - f.centre[0], dy = p.y - f.centre[1], dz = p.z - f.centre[2];
    r2 = std::max(r2, dx * dx + dy * dy + dz * dz);
  }
  f.radius = r2 > 0 ? std::sqrt(r2) : 1;
  return f;
}

Camera camera(const Framing& f, const View& v, double aspect) {
  // Keep in step with camera() in viewer_html.cpp's script.
  const double deg = std::numbers::pi / 180;
  const double az = v.azimuth_deg * deg, el = v.elevation_deg * deg;
  const double half = kFieldOfViewDeg * deg / 2;
  const double distance = f.radius / std::sin(half) / v.zoom;
  const double d[3] = {std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};
  const double eye[3] = {f.centre[0] + distance * d[0], f.centre[1] + distance * d[1], f.centre[2] + distance * d[2]};
  // Right = up x back, true up = back x right, with back = d (the eye's side).
  const double up[3] = {0, 1, 0};
  double r[3] = {up[1] * d[2] - up[2] * d[1], up[2] * d[0] - up[0] * d[2], up[0] * d[1] - up[1] * d[0]};
  const double rl = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  for (double& x : r) x /= rl;
  const double u[3] = {d[1] * r[2] - d[2] * r[1], d[2] * r[0] - d[0] * r[2], d[0] * r[1] - d[1] * r[0]};
  const double near = std::max(distance - 1.05 * f.radius, 0.01 * f.radius);
  const double far = distance + 1.05 * f.radius;
  const double fy = 1 / std::tan(half), fx = fy / aspect;
  // Rows of the view matrix: r, u, d, each with -dot(axis, eye).
  const double view[3][4] = {
      {r[0], r[1], r[2], -(r[0] * eye[0] + r[1] * eye[1] + r[2] * eye[2])},
      {u[0], u[1], u[2], -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2])},
      {d[0], d[1], d[2], -(d[0] * eye[0] + d[1] * eye[1] + d[2] * eye[2])},
  };
  const double a = -(far + near) / (far - near), b = -2 * far * near / (far - near);
  double m[4][4] = {};  // m[row][column]
  for (int c = 0; c < 4; ++c) {
    m[0][c] = fx * view[0][c];
    m[1][c] = fy * view[1][c];
    m[2][c] = a * view[2][c] + (c == 3 ? b : 0);
    m[3][c] = -view[2][c];
  }
  Camera cam;
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) cam.view_projection[4 * c + row] = static_cast<float>(m[row][c]);
  for (int i = 0; i < 3; ++i) cam.eye[i] = static_cast<float>(eye[i]);
  return cam;
}

std::string vertex_main() {
  return R"(
layout(location = 0) in vec3 scene_position;
layout(location = 1) in vec3 scene_normal;
layout(location = 2) in highp uint scene_code;
uniform mat4 scene_view_projection;
out vec3 scene_world;
out vec3 scene_original;
out vec3 scene_decoded;
void main() {
  scene_world = scene_position;
  scene_original = scene_normal;
  scene_decoded = normpack_decode(scene_code);
  gl_Position = scene_view_projection * vec4(scene_position, 1.0);
}
)";
}

std::string vertex_shader(const gpu::ShaderDecoder& decoder) { return decoder.version + decoder.source + vertex_main(); }

std::string fragment_shader() {
  std::string stops;
  for (std::size_t i = 0; i < kRamp.size(); ++i)
    stops += std::string(i ? ",\n  " : "  ") + "vec3(" + glsl_float(kRamp[i][0]) + ", " + glsl_float(kRamp[i][1]) +
             ", " + glsl_float(kRamp[i][2]) + ")";
  const std::string n = std::to_string(kRamp.size());
  return "#version 300 es\nprecision highp float;\nprecision highp int;\nconst vec3 scene_ramp[" + n + "] = vec3[" +
         n + "](\n" + stops + ");\n" + R"(
in vec3 scene_world;
in vec3 scene_original;
in vec3 scene_decoded;
uniform vec3 scene_eye;
uniform int scene_mode;
uniform float scene_scale_deg;
out vec4 scene_colour;

vec3 ramp(float t) {
  float x = clamp(t, 0.0, 1.0) * float(scene_ramp.length() - 1);
  int i = min(int(floor(x)), scene_ramp.length() - 2);
  return mix(scene_ramp[i], scene_ramp[i + 1], x - float(i));
}

// A studio: a sky gradient over a dark floor, eight tall bright panels round
// the horizon and a thin bright ring just above it. Their sharp edges, seen
// in the reflection, bend wherever the normals err.
vec3 environment(vec3 r) {
  float up = r.y;
  vec3 c = up > 0.0 ? mix(vec3(0.45, 0.50, 0.58), vec3(0.08, 0.13, 0.30), sqrt(up))
                    : mix(vec3(0.28, 0.24, 0.20), vec3(0.04, 0.04, 0.04), sqrt(-up));
  float az = atan(r.z, r.x);
  float panel = smoothstep(0.80, 0.86, cos(8.0 * az)) * (1.0 - smoothstep(0.50, 0.56, abs(up - 0.25)));
  float ring = 1.0 - smoothstep(0.02, 0.035, abs(up - 0.08));
  return c + vec3(1.8) * panel + vec3(1.3, 1.15, 0.9) * ring;
}

vec3 shade(vec3 n, vec3 v) {
  if (dot(n, v) < 0.0) n = -n;  // a back face seen through a hole
  const vec3 key = vec3(0.4472136, 0.7745967, 0.4472136);  // normalize(1, sqrt(3), 1)
  vec3 h = normalize(key + v);
  float diffuse = max(dot(n, key), 0.0);
  float specular = pow(max(dot(n, h), 0.0), 300.0);
  float fresnel = 0.25 + 0.75 * pow(1.0 - max(dot(n, v), 0.0), 5.0);
  vec3 albedo = vec3(0.30, 0.27, 0.24);
  return albedo * (0.15 + 0.85 * diffuse) + vec3(1.6) * specular + fresnel * environment(reflect(-v, n));
}

void main() {
  vec3 a = normalize(scene_original);
  vec3 b = normalize(scene_decoded);
  // atan of |a x b| over a . b keeps its precision at small angles, where acos loses it.
  float angle = degrees(atan(length(cross(a, b)), dot(a, b)));
  if (scene_mode == 3) {
    uint u = uint(clamp(angle / 180.0, 0.0, 1.0) * 16777215.0 + 0.5);
    scene_colour = vec4(float(u >> 16u) / 255.0, float((u >> 8u) & 255u) / 255.0, float(u & 255u) / 255.0, 1.0);
    return;
  }
  vec3 c;
  if (scene_mode == 2) {
    c = ramp(angle / scene_scale_deg);
  } else {
    vec3 v = normalize(scene_eye - scene_world);
    c = pow(clamp(shade(scene_mode == 0 ? a : b, v), 0.0, 1.0), vec3(1.0 / 2.2));
  }
  scene_colour = vec4(c, 1.0);
}
)";
}

std::array<std::uint8_t, 3> ramp(double t) {
  const double x = std::clamp(t, 0.0, 1.0) * (kRamp.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(std::floor(x)), kRamp.size() - 2);
  const double f = x - i;
  std::array<std::uint8_t, 3> out{};
  for (int c = 0; c < 3; ++c)
    out[c] = static_cast<std::uint8_t>(std::lround(255 * (kRamp[i][c] + f * (kRamp[i + 1][c] - kRamp[i][c]))));
  return out;
}

double nice_scale(double bound_deg) {
  if (!(bound_deg > 0)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(bound_deg)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= bound_deg * (1 - 1e-12)) return m * p;
  return 10 * p;
}

}  // namespace normpack::render
