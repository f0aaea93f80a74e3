#include "render/viewer_html.hpp"

#include <cstdio>
#include <vector>

namespace normpack::render {

namespace {

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// A JSON string literal, safe inside a <script> element (no "</").
std::string js_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '<') {
      out += "\\u003c";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char e[8];
      std::snprintf(e, sizeof e, "\\u%04x", c);
      out += e;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string number(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

// Everything but the data: the page's style, controls and script.
constexpr const char* kScript = R"JS(
"use strict";
function fromBase64(text, Type) {
  const bytes = atob(text), u8 = new Uint8Array(bytes.length);
  for (let i = 0; i < bytes.length; ++i) u8[i] = bytes.charCodeAt(i);
  return new Type(u8.buffer);
}
function fail(message) {
  window.normpackStatus = "error: " + message;
  document.getElementById("status").textContent = message;
  console.error("normpack view: " + message);
}
// The camera of scene.cpp's camera(), in the same double arithmetic.
function camera(view, aspect) {
  const deg = Math.PI / 180, az = view.azimuth * deg, el = view.elevation * deg;
  const half = NP.fov * deg / 2, f = NP.framing;
  const distance = f.radius / Math.sin(half) / view.zoom;
  const d = [Math.cos(el) * Math.sin(az), Math.sin(el), Math.cos(el) * Math.cos(az)];
  const eye = [f.centre[0] + distance * d[0], f.centre[1] + distance * d[1], f.centre[2] + distance * d[2]];
  const up = [0, 1, 0];
  const r = [up[1] * d[2] - up[2] * d[1], up[2] * d[0] - up[0] * d[2], up[0] * d[1] - up[1] * d[0]];
  const rl = Math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  for (let i = 0; i < 3; ++i) r[i] /= rl;
  const u = [d[1] * r[2] - d[2] * r[1], d[2] * r[0] - d[0] * r[2], d[0] * r[1] - d[1] * r[0]];
  const near = Math.max(distance - 1.05 * f.radius, 0.01 * f.radius), far = distance + 1.05 * f.radius;
  const fy = 1 / Math.tan(half), fx = fy / aspect;
  const v = [
    [r[0], r[1], r[2], -(r[0] * eye[0] + r[1] * eye[1] + r[2] * eye[2])],
    [u[0], u[1], u[2], -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2])],
    [d[0], d[1], d[2], -(d[0] * eye[0] + d[1] * eye[1] + d[2] * eye[2])]];
  const a = -(far + near) / (far - near), b = -2 * far * near / (far - near);
  const m = new Float32Array(16);
  for (let c = 0; c < 4; ++c) {
    m[4 * c + 0] = fx * v[0][c];
    m[4 * c + 1] = fy * v[1][c];
    m[4 * c + 2] = a * v[2][c] + (c === 3 ? b : 0);
    m[4 * c + 3] = -v[2][c];
  }
  return {matrix: m, eye: new Float32Array(eye)};
}
function compile(gl, type, source) {
  const s = gl.createShader(type);
  gl.shaderSource(s, source);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS))
    throw new Error((type === gl.VERTEX_SHADER ? "vertex" : "fragment") + " shader did not compile: " +
                    gl.getShaderInfoLog(s));
  return s;
}
function start() {
  const settings = new URLSearchParams(location.hash.slice(1));
  const view = {azimuth: NP.view.azimuth, elevation: NP.view.elevation, zoom: NP.view.zoom};
  for (const k of ["azimuth", "elevation", "zoom"]) if (settings.has(k)) view[k] = parseFloat(settings.get(k));
  const modes = {original: 0, decoded: 1, difference: 2};
  let mode = modes[settings.get("mode")] ?? 1;
  document.querySelector('input[value="' + Object.keys(modes)[mode] + '"]').checked = true;
  const canvas = document.getElementById("view");
  const fixed = settings.has("size") ? parseInt(settings.get("size"), 10) : 0;
  const gl = canvas.getContext("webgl2", {antialias: false, alpha: false, preserveDrawingBuffer: true});
  if (!gl) return fail("this browser has no WebGL 2");
  let program;
  try {
    program = gl.createProgram();
    gl.attachShader(program, compile(gl, gl.VERTEX_SHADER, document.getElementById("vertex").textContent));
    gl.attachShader(program, compile(gl, gl.FRAGMENT_SHADER, document.getElementById("fragment").textContent));
    gl.linkProgram(program);
    if (!gl.getProgramParameter(program, gl.LINK_STATUS))
      throw new Error("program did not link: " + gl.getProgramInfoLog(program));
  } catch (e) {
    return fail(e.message);
  }
  const vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  const attribute = (index, data, size, integer) => {
    gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
    gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
    if (integer) gl.vertexAttribIPointer(index, size, gl.UNSIGNED_INT, 0, 0);
    else gl.vertexAttribPointer(index, size, gl.FLOAT, false, 0, 0);
    gl.enableVertexAttribArray(index);
  };
  attribute(0, fromBase64(NP.positions, Float32Array), 3, false);
  attribute(1, fromBase64(NP.normals, Float32Array), 3, false);
  attribute(2, fromBase64(NP.codes, Uint32Array), 1, true);
  const indices = fromBase64(NP.indices, Uint32Array);
  gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, gl.createBuffer());
  gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STATIC_DRAW);
  gl.useProgram(program);
  if (NP.words.length) {
    // The decoder's words: an R32UI texture, NP.textureWidth texels a row (docs/gpu.md).
    const words = fromBase64(NP.words, Uint32Array), rows = Math.ceil(words.length / NP.textureWidth);
    const texels = new Uint32Array(rows * NP.textureWidth);
    texels.set(words);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, gl.createTexture());
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.R32UI, NP.textureWidth, rows, 0, gl.RED_INTEGER, gl.UNSIGNED_INT, texels);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.uniform1i(gl.getUniformLocation(program, "normpack_words"), 0);
  }
  const where = (name) => gl.getUniformLocation(program, name);
  const scale = document.getElementById("scale");
  function draw() {
    const side = fixed || Math.max(64, Math.min(window.innerWidth - 24, window.innerHeight - 110));
    if (canvas.width !== side) canvas.width = canvas.height = side;
    canvas.style.width = canvas.style.height = side + "px";
    gl.viewport(0, 0, side, side);
    gl.enable(gl.DEPTH_TEST);
    gl.clearColor(1, 1, 1, 0);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    const cam = camera(view, 1);
    gl.uniformMatrix4fv(where("scene_view_projection"), false, cam.matrix);
    gl.uniform3fv(where("scene_eye"), cam.eye);
    gl.uniform1i(where("scene_mode"), mode);
    gl.uniform1f(where("scene_scale_deg"), NP.scale);
    gl.drawElements(gl.TRIANGLES, indices.length, gl.UNSIGNED_INT, 0);
    const e = gl.getError();
    if (e !== gl.NO_ERROR) return fail("WebGL error " + e);
    scale.style.visibility = mode === 2 ? "visible" : "hidden";
    window.normpackStatus = "ready";
  }
  for (const input of document.querySelectorAll('input[name="mode"]'))
    input.addEventListener("change", () => { mode = modes[input.value]; draw(); });
  let dragging = null;
  canvas.addEventListener("mousedown", (e) => { dragging = [e.clientX, e.clientY]; });
  window.addEventListener("mouseup", () => { dragging = null; });
  window.addEventListener("mousemove", (e) => {
    if (!dragging) return;
    view.azimuth -= 0.4 * (e.clientX - dragging[0]);
    view.elevation = Math.max(-89, Math.min(89, view.elevation + 0.4 * (e.clientY - dragging[1])));
    dragging = [e.clientX, e.clientY];
    draw();
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    view.zoom = Math.max(0.25, Math.min(8, view.zoom * Math.exp(-0.001 * e.deltaY)));
    draw();
  }, {passive: false});
  window.addEventListener("resize", draw);
  draw();
}
window.addEventListener("load", () => { try { start(); } catch (e) { fail(e.message); } });
)JS";

constexpr const char* kStyle = R"CSS(
body { font: 14px sans-serif; margin: 12px; color: #222; background: #fff; }
#bar { margin-bottom: 8px; }
#bar label { margin-right: 12px; }
#codec { font-weight: bold; }
#status { color: #b00; }
#frame { display: inline-block; border: 1px solid #ccc; }
canvas { display: block; cursor: grab; }
#scale { margin-top: 4px; font-size: 12px; }
#scale span { display: inline-block; vertical-align: middle; width: 240px; height: 12px; }
)CSS";

}  // namespace

std::string base64(const void* data, std::size_t size) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const std::uint32_t v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
    for (int s = 18; s >= 0; s -= 6) out += table[(v >> s) & 63];
  }
  if (i < size) {
    const std::uint32_t v = (p[i] << 16) | (i + 1 < size ? p[i + 1] << 8 : 0);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < size ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string viewer_html(const ViewerContent& c) {
  std::vector<float> xyz;
  xyz.reserve(3 * c.positions.size());
  for (const Vec3& p : c.positions) {
    xyz.push_back(static_cast<float>(p.x));
    xyz.push_back(static_cast<float>(p.y));
    xyz.push_back(static_cast<float>(p.z));
  }
  const Framing f = frame(c.positions);
  const double scale = c.scale_deg;
  std::string ramp_css;
  for (int i = 0; i <= 8; ++i) {
    const auto rgb = ramp(i / 8.0);
    char stop[40];
    std::snprintf(stop, sizeof stop, "%srgb(%d,%d,%d)", i ? "," : "", rgb[0], rgb[1], rgb[2]);
    ramp_css += stop;
  }
  char bound[64];
  std::snprintf(bound, sizeof bound, "%.4g", c.bound_deg);
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>normpack view: " +
       html_escape(c.title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  h += "<div id=\"bar\"><span id=\"codec\">" + html_escape(c.codec) + "</span>: " + std::to_string(c.bits) +
       " bits, certified bound " + bound + "&deg;. " + html_escape(c.title) + ".<br>Shading: ";
  for (const char* m : {"original", "decoded", "difference"})
    h += std::string("<label><input type=\"radio\" name=\"mode\" value=\"") + m + "\"> " + m + "</label>";
  h += "<br><small>" + html_escape(c.note) +
       " Drag to orbit, wheel to zoom.</small> <span id=\"status\"></span></div>\n";
  h += "<div id=\"frame\"><canvas id=\"view\" width=\"512\" height=\"512\"></canvas></div>\n";
  h += "<div id=\"scale\">difference: 0&deg; <span style=\"background: linear-gradient(to right," + ramp_css +
       ")\"></span> " + number(scale) + "&deg; (angle between the original and the decoded normal)</div>\n";
  // The programs as scene.hpp gives them; the decoder's source is normpack's GLSL ES decoder.
  h += "<script type=\"x-shader/x-vertex\" id=\"vertex\">" + vertex_shader(*c.decoder) + "</script>\n";
  h += "<script type=\"x-shader/x-fragment\" id=\"fragment\">" + fragment_shader() + "</script>\n";
  h += "<script>\nconst NP = {\n";
  h += "  positions: \"" + base64(xyz.data(), xyz.size() * 4) + "\",\n";
  h += "  normals: \"" + base64(c.normals.data(), c.normals.size() * sizeof(Float3)) + "\",\n";
  h += "  codes: \"" + base64(c.codes.data(), c.codes.size() * 4) + "\",\n";
  h += "  indices: \"" + base64(c.indices.data(), c.indices.size() * 4) + "\",\n";
  h += "  words: \"" + base64(c.decoder->words.data(), c.decoder->words.size() * 4) + "\",\n";
  h += "  textureWidth: " + std::to_string(gpu::kTextureWidth) + ",\n";
  h += "  framing: {centre: [" + number(f.centre[0]) + ", " + number(f.centre[1]) + ", " + number(f.centre[2]) +
       "], radius: " + number(f.radius) + "},\n";
  h += "  fov: " + number(kFieldOfViewDeg) + ",\n";
  h += "  view: {azimuth: " + number(c.view.azimuth_deg) + ", elevation: " + number(c.view.elevation_deg) +
       ", zoom: " + number(c.view.zoom) + "},\n";
  h += "  scale: " + number(scale) + ",\n";
  h += "  codec: " + js_string(c.codec) + "\n};\n";
  h += kScript;
  h += "</script>\n</body>\n</html>\n";
  return h;
}

}  // namespace normpack::render
