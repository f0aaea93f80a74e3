// normpack's VectorCodec beside zfp (Lindstrom 2014, "Fixed-Rate Compressed
// Floating-Point Arrays"; Debian libzfp-dev) at equal bits per vector, in one
// run, on three fields of float32 3-vectors: a smooth ABC flow, a
// turbulence-like field of random divergence-free Fourier modes with a
// k^-5/3 spectrum, and the Stanford bunny's vertex normals scaled by vertex
// area. For each method and bit budget it measures what a user of a vector
// field asks about (angle, magnitude, |v - v'|) on every vector, and for
// normpack prints the certified bound beside the measurement.
//
// Usage: normpack_bench_vectors_zfp [--n N] [--mesh PATH] [--budgets 24,32,40]
//                                   [--reps R] [--modes M] [--table-free] [--csv PATH]
// --n: grid points per axis; --modes: the turbulence's Fourier modes;
// --table-free: direction codecs without a table of codes only (they build
// in milliseconds; the 17-bit geodesic table takes seconds). The Markdown
// table goes to standard output; --csv writes every column.
// docs/vectors.md reads a run of it.
//
// zfp runs on the three components as three strided scalar fields over the
// interleaved array (3-D for the grids, 1-D in vertex order for the mesh),
// not as one 4-D field with the component as its fourth axis: zfp's blocks
// are 4 values wide on every axis, so a 3-long axis would be padded to 4 in
// every block (a quarter of a fixed-rate budget spent on padding), and the
// three components of one vector are not samples of a smooth function along
// that axis, which is what zfp's decorrelating transform assumes.
#include <zfp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "normpack/codec.hpp"
#include "normpack/mesh.hpp"
#include "normpack/vec3.hpp"
#include "normpack/vector_codec.hpp"

namespace {

using normpack::Float3;
using normpack::Vec3;

struct Field {
  std::string name;
  std::vector<Float3> v;
  std::size_t nx = 0, ny = 0, nz = 0;  // ny = nz = 0: a 1-D array of nx vectors
  bool grid() const { return nz != 0; }
};

// ---- the fields ---------------------------------------------------------------------

// Arnold-Beltrami-Childress flow with Dombre et al.'s A = 1, B = sqrt(2/3),
// C = sqrt(1/3) on [0, 2 pi)^3: smooth, periodic, fully 3-D (Taylor-Green's
// third component is 0 everywhere and its grid has exact zeros).
Field abc_flow(std::size_t n) {
  Field f{"ABC flow", {}, n, n, n};
  f.v.resize(n * n * n);
  const double a = 1, b = std::sqrt(2.0 / 3), c = std::sqrt(1.0 / 3), h = 2 * normpack::kPi / double(n);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = 0; i < n; ++i) {
        const double x = h * double(i), y = h * double(j), z = h * double(k);
        f.v[(k * n + j) * n + i] = normpack::to_float3(
            {a * std::sin(z) + c * std::cos(y), b * std::sin(x) + a * std::cos(z), c * std::sin(y) + b * std::cos(x)});
      }
  return f;
}

// A sum of `modes` Fourier modes a cos(k.x + phi) with integer wave vectors
// (periodic on the grid) of length 1 to n/4 and random phases, each
// amplitude perpendicular to its k (so each mode, and the sum, is
// divergence-free). |k| is drawn uniformly, so the energy in a band dk is
// the modes in it (a constant number) times |a|^2: |a| = |k|^(-5/6) gives
// Kolmogorov's E(k) ~ k^(-5/3).
Field turbulence(std::size_t n, unsigned modes, std::uint32_t seed) {
  Field f{"turbulence", {}, n, n, n};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  const double kmax = std::max(2.0, double(n) / 4);
  struct Mode {
    Vec3 k, a;
    double phi;
  };
  std::vector<Mode> m;
  while (m.size() < modes) {
    const Vec3 dir = normpack::normalized({gauss(rng), gauss(rng), gauss(rng)});
    const double len = 1 + (kmax - 1) * uni(rng);
    const Vec3 k{std::round(len * dir.x), std::round(len * dir.y), std::round(len * dir.z)};
    const double kl = normpack::norm(k);
    if (kl == 0) continue;
    // A random direction perpendicular to k.
    const Vec3 r{gauss(rng), gauss(rng), gauss(rng)};
    const Vec3 p = r - (normpack::dot(r, k) / (kl * kl)) * k;
    if (normpack::norm(p) < 1e-6) continue;
    m.push_back({k, std::pow(kl, -5.0 / 6) * normpack::normalized(p), 2 * normpack::kPi * uni(rng)});
  }
  f.v.resize(n * n * n);
  const double h = 2 * normpack::kPi / double(n);
  for (std::size_t kz = 0; kz < n; ++kz)
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = 0; i < n; ++i) {
        const Vec3 x{h * double(i), h * double(j), h * double(kz)};
        Vec3 s{};
        for (const Mode& md : m) s = s + std::cos(normpack::dot(md.k, x) + md.phi) * md.a;
        f.v[(kz * n + j) * n + i] = normpack::to_float3(s);
      }
  return f;
}

// The mesh's area-weighted vertex normals, each scaled by its vertex area
// (a third of the area of every triangle at it): the shape of a per-vertex
// force or flux. Unused vertices get area 0: zero vectors.
Field mesh_field(const std::filesystem::path& path) {
  const normpack::Mesh mesh = normpack::read_mesh(path);
  const std::vector<Vec3> pos = mesh.positions();
  const normpack::MeshTriangles tris = mesh.triangles();
  const normpack::VertexNormals vn = normpack::compute_vertex_normals(pos, tris.vertices);
  std::vector<double> area(pos.size(), 0.0);
  for (const auto& t : tris.vertices) {
    const double a = 0.5 * normpack::norm(normpack::cross(pos[t[1]] - pos[t[0]], pos[t[2]] - pos[t[0]]));
    for (std::uint32_t i : t) area[i] += a / 3;
  }
  Field f{"bunny normals x area", {}, pos.size(), 0, 0};
  f.v.resize(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const Float3 u = vn.normals[i];
    f.v[i] = normpack::to_float3(area[i] * normpack::to_vec3(u));
  }
  return f;
}

// ---- measuring ----------------------------------------------------------------------

struct Errors {
  double max_angle = 0, sum_angle = 0, max_angle_big = 0;  // radians
  std::size_t angles = 0;
  double max_rel_magnitude = 0, max_rel_error = 0, max_abs_error = 0;
  std::size_t zeroed = 0;  // non-zero vectors that decoded to exactly zero
  std::size_t zeros_not_kept = 0;  // zero vectors that decoded to non-zero
};

// Angles between non-zero originals and non-zero decodes; a non-zero vector
// decoded to zero has no angle and is counted in `zeroed` (its relative
// errors are then 1). max_angle_big: over |v| >= 10% of the field's largest.
Errors measure(const std::vector<Float3>& in, const std::vector<Float3>& out, double field_max) {
  Errors e;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Vec3 a = normpack::to_vec3(in[i]), b = normpack::to_vec3(out[i]);
    const double m = normpack::norm(a), mb = normpack::norm(b), d = normpack::norm(a - b);
    e.max_abs_error = std::max(e.max_abs_error, d);
    if (m == 0) {
      if (mb != 0) ++e.zeros_not_kept;
      continue;
    }
    e.max_rel_magnitude = std::max(e.max_rel_magnitude, std::abs(mb - m) / m);
    e.max_rel_error = std::max(e.max_rel_error, d / m);
    if (mb == 0) {
      ++e.zeroed;
      continue;
    }
    const double ang = normpack::angle_between(a, b);
    e.max_angle = std::max(e.max_angle, ang);
    e.sum_angle += ang;
    ++e.angles;
    if (m >= 0.1 * field_max) e.max_angle_big = std::max(e.max_angle_big, ang);
  }
  return e;
}

double field_max_magnitude(const Field& f) {
  double mx = 0;
  for (const Float3& v : f.v) mx = std::max(mx, normpack::norm(normpack::to_vec3(v)));
  return mx;
}

// The best of `reps` runs after one untimed run, in seconds: the first run
// pays for what a codec builds on first use (tables, grids) and for page
// faults; the machine is shared, and the fastest run is the one least
// disturbed by others.
double best_time(unsigned reps, const std::function<void()>& run) {
  run();
  double best = 1e300;
  for (unsigned r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    run();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

struct Row {
  std::string field, method, mode, setting;
  unsigned budget = 0;
  double bits = 0;
  Errors err;
  double field_max = 0;
  double encode_mvps = 0, decode_mvps = 0;
  // normpack's certified bounds (NaN: not bounded by this mode).
  double bound_angle = NAN, bound_rel_magnitude = NAN, bound_abs_error = NAN, bound_rel_error = NAN;
  double zfp_tolerance = NAN;  // fixed-accuracy: zfp's per-component tolerance
};

// ---- zfp ----------------------------------------------------------------------------

struct ZfpSetting {
  bool fixed_rate = true;
  double rate = 0;  // bits per scalar
  int minexp = 0;   // fixed accuracy: tolerance 2^minexp per component
};

class Zfp {
 public:
  explicit Zfp(const Field& f) : f_(f) {}

  // Compresses the three components into one stream; returns its bits.
  std::size_t compress(const ZfpSetting& s) {
    zfp_stream* zs = zfp_stream_open(nullptr);
    if (s.fixed_rate)
      actual_rate_ = zfp_stream_set_rate(zs, s.rate, zfp_type_float, f_.grid() ? 3 : 1, zfp_false);
    else
      zfp_stream_set_accuracy(zs, std::ldexp(1.0, s.minexp));
    std::size_t max_bytes = 0;
    for (int c = 0; c < 3; ++c) {
      zfp_field* fld = make_field(const_cast<Float3*>(f_.v.data()), c);
      max_bytes += zfp_stream_maximum_size(zs, fld);
      zfp_field_free(fld);
    }
    buffer_.assign(max_bytes + 64, 0);
    bitstream* bs = stream_open(buffer_.data(), buffer_.size());
    zfp_stream_set_bit_stream(zs, bs);
    zfp_stream_rewind(zs);
    std::size_t bytes = 0;
    for (int c = 0; c < 3; ++c) {
      zfp_field* fld = make_field(const_cast<Float3*>(f_.v.data()), c);
      bytes = zfp_compress(zs, fld);
      zfp_field_free(fld);
      if (bytes == 0) throw std::runtime_error("zfp_compress failed on " + f_.name);
    }
    zfp_stream_close(zs);
    stream_close(bs);
    setting_ = s;
    return bytes * 8;
  }

  void decompress(std::vector<Float3>& out) {
    out.resize(f_.v.size());
    zfp_stream* zs = zfp_stream_open(nullptr);
    if (setting_.fixed_rate)
      zfp_stream_set_rate(zs, setting_.rate, zfp_type_float, f_.grid() ? 3 : 1, zfp_false);
    else
      zfp_stream_set_accuracy(zs, std::ldexp(1.0, setting_.minexp));
    bitstream* bs = stream_open(buffer_.data(), buffer_.size());
    zfp_stream_set_bit_stream(zs, bs);
    zfp_stream_rewind(zs);
    for (int c = 0; c < 3; ++c) {
      zfp_field* fld = make_field(out.data(), c);
      const std::size_t r = zfp_decompress(zs, fld);
      zfp_field_free(fld);
      if (r == 0) throw std::runtime_error("zfp_decompress failed on " + f_.name);
    }
    zfp_stream_close(zs);
    stream_close(bs);
  }

  double actual_rate() const { return actual_rate_; }

 private:
  zfp_field* make_field(Float3* base, int component) const {
    float* p = reinterpret_cast<float*>(base) + component;
    zfp_field* fld;
    if (f_.grid()) {
      fld = zfp_field_3d(p, zfp_type_float, f_.nx, f_.ny, f_.nz);
      zfp_field_set_stride_3d(fld, 3, ptrdiff_t(3 * f_.nx), ptrdiff_t(3 * f_.nx * f_.ny));
    } else {
      fld = zfp_field_1d(p, zfp_type_float, f_.nx);
      zfp_field_set_stride_1d(fld, 3);
    }
    return fld;
  }

  const Field& f_;
  std::vector<unsigned char> buffer_;
  ZfpSetting setting_;
  double actual_rate_ = 0;
};

Row zfp_row(const Field& f, double field_max, unsigned budget, bool fixed_rate, unsigned reps) {
  Zfp z(f);
  ZfpSetting s;
  s.fixed_rate = fixed_rate;
  const double n = double(f.v.size());
  Row row;
  row.field = f.name;
  row.method = "zfp";
  row.budget = budget;
  if (fixed_rate) {
    s.rate = budget / 3.0;
    z.compress(s);
    row.mode = "fixed-rate";
    std::ostringstream os;
    os << "rate " << z.actual_rate() << " bits/scalar";
    row.setting = os.str();
  } else {
    // zfp rounds a tolerance down to a power of two; the compressed size
    // falls as the exponent rises. Bisect for the exponent whose size per
    // vector is nearest the budget. A field whose size stops growing below
    // the budget (zfp at float32's precision) ends at the smallest exponent
    // tried, its largest size.
    const auto bits_at = [&](int e) {
      s.minexp = e;
      return double(z.compress(s)) / n;
    };
    int lo = -60, hi = int(std::ceil(std::log2(std::max(field_max, 1e-30)))) + 2;  // bits_at(hi) is the least
    while (hi - lo > 1) {
      const int mid = lo + (hi - lo) / 2;
      (bits_at(mid) > budget ? lo : hi) = mid;
    }
    const int e = std::abs(bits_at(lo) - budget) < std::abs(bits_at(hi) - budget) ? lo : hi;
    s.minexp = e;
    z.compress(s);
    row.mode = "fixed-accuracy";
    row.zfp_tolerance = std::ldexp(1.0, e);
    std::ostringstream os;
    os << "tolerance 2^" << e;
    row.setting = os.str();
  }
  std::size_t bits = 0;
  const double enc = best_time(reps, [&] { bits = z.compress(s); });
  std::vector<Float3> out;
  const double dec = best_time(reps, [&] { z.decompress(out); });
  row.bits = double(bits) / n;
  row.encode_mvps = n / enc / 1e6;
  row.decode_mvps = n / dec / 1e6;
  row.err = measure(f.v, out, field_max);
  row.field_max = field_max;
  return row;
}

// ---- normpack -----------------------------------------------------------------------

enum class Mode { angle_rel_magnitude, abs_error, rel_error };

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::angle_rel_magnitude: return "log: angle + rel magnitude";
    case Mode::abs_error: return "linear: abs error";
    case Mode::rel_error: return "log: rel error";
  }
  return "";
}

// The targets of tightness t: the angle (t radians, in degrees) and the
// relative magnitude t contribute alike to |v - v'| / |v|; the absolute
// target is t times the field's largest magnitude.
normpack::VectorTargets targets_at(Mode m, double t, double lo, double hi, bool table_free) {
  normpack::VectorTargets tg;
  tg.table_free_only = table_free;
  switch (m) {
    case Mode::angle_rel_magnitude:
      tg.max_angle_deg = normpack::degrees(t);
      tg.max_rel_magnitude = t;
      tg.min_magnitude = lo;
      break;
    case Mode::abs_error:
      tg.max_abs_error = t * hi;
      tg.min_magnitude = 0;
      break;
    case Mode::rel_error:
      tg.max_rel_error = t;
      tg.min_magnitude = lo;
      break;
  }
  tg.max_magnitude = hi;
  return tg;
}

// The tightest targets (bisected over t on a log scale) whose fewest-bits
// spec has at most `budget` bits, and that spec.
std::pair<normpack::VectorTargets, normpack::VectorCodecSpec> spec_for_budget(Mode m, unsigned budget, double lo,
                                                                             double hi, bool table_free) {
  double tl = 1e-7, th = 1.0;  // bits(th) <= budget < bits(tl)
  const auto bits_at = [&](double t) -> unsigned {
    const auto s = normpack::fewest_bits_for_vectors(targets_at(m, t, lo, hi, table_free));
    return s ? s->direction.bits + s->magnitude_bits : 65;
  };
  if (bits_at(th) > budget) throw std::runtime_error(std::string(mode_name(m)) + ": no spec within the budget");
  if (bits_at(tl) <= budget) th = tl;
  // 10 halvings of 7 decades: targets within 1.6% of the tightest that
  // fits, finer than one bit's step (a factor 1.4 to 2); each search costs
  // tens of milliseconds.
  for (int it = 0; it < 10 && th != tl; ++it) {
    const double mid = std::sqrt(tl * th);
    (bits_at(mid) <= budget ? th : tl) = mid;
  }
  const normpack::VectorTargets tg = targets_at(m, th, lo, hi, table_free);
  return {tg, *normpack::fewest_bits_for_vectors(tg)};
}

std::string target_text(const normpack::VectorTargets& t) {
  std::ostringstream os;
  os.precision(3);
  if (t.max_angle_deg) os << "angle " << *t.max_angle_deg << " deg ";
  if (t.max_rel_magnitude) os << "rel mag " << *t.max_rel_magnitude << " ";
  if (t.max_abs_error) os << "abs " << *t.max_abs_error << " ";
  if (t.max_rel_error) os << "rel " << *t.max_rel_error << " ";
  os << "over [" << t.min_magnitude << ", " << t.max_magnitude << "]";
  return os.str();
}

Row normpack_row(const Field& f, double field_max, double lo, unsigned budget, Mode m, unsigned reps,
                 bool table_free, std::map<std::string, std::unique_ptr<normpack::VectorCodec>>& cache) {
  const auto [tg, spec] = spec_for_budget(m, budget, lo, field_max, table_free);
  auto& vc = cache[spec.name()];
  if (!vc) vc = std::make_unique<normpack::VectorCodec>(spec);
  const std::size_t n = f.v.size();
  std::vector<std::uint64_t> codes(n);
  std::vector<Float3> out(n);
  normpack::VectorEncodeReport rep;
  const double enc = best_time(reps, [&] { rep = vc->encode(f.v, codes); });
  if (!rep.ok())
    throw std::runtime_error(f.name + ": " + vc->name() + " refused " + std::to_string(rep.invalid_count) +
                             " invalid and " + std::to_string(rep.out_of_range_count) + " out-of-range vectors");
  const double dec = best_time(reps, [&] { vc->decode(codes, out); });
  Row row;
  row.field = f.name;
  row.method = "normpack";
  row.mode = mode_name(m);
  row.setting = vc->name() + " for " + target_text(tg);
  row.budget = budget;
  row.bits = vc->bits();
  row.encode_mvps = double(n) / enc / 1e6;
  row.decode_mvps = double(n) / dec / 1e6;
  row.err = measure(f.v, out, field_max);
  row.field_max = field_max;
  const normpack::VectorBounds& b = vc->bounds();
  row.bound_angle = b.max_angle;
  row.bound_abs_error = b.max_abs_error;
  if (b.max_rel_magnitude) row.bound_rel_magnitude = *b.max_rel_magnitude;
  if (b.max_rel_error) row.bound_rel_error = *b.max_rel_error;
  return row;
}

// ---- output -------------------------------------------------------------------------

std::string num(double x, int digits = 3) {
  if (std::isnan(x)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

std::string with_bound(double measured, double bound) {
  return std::isnan(bound) ? num(measured) : num(measured) + " (" + num(bound) + ")";
}

void print_markdown(const std::vector<Row>& rows) {
  // Pipes inside a cell are escaped: Markdown would read them as cell breaks.
  std::cout << "| field | method | bits/vector | max angle deg (bound) | mean angle deg"
               " | max angle deg, \\|v\\| >= 10% max | max rel magnitude (bound) | max \\|v-v'\\|/\\|v\\| (bound)"
               " | max \\|v-v'\\| (bound) | max \\|v-v'\\| / max \\|v\\| (bound) | zeroed | encode M/s | decode M/s |\n";
  std::cout << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Row& r : rows) {
    const Errors& e = r.err;
    const double mean = e.angles ? e.sum_angle / double(e.angles) : 0;
    std::cout << "| " << r.field << " | " << r.method << " " << r.mode << " | " << num(r.bits, 4) << " | "
              << with_bound(normpack::degrees(e.max_angle), normpack::degrees(r.bound_angle)) << " | "
              << num(normpack::degrees(mean)) << " | " << num(normpack::degrees(e.max_angle_big)) << " | "
              << with_bound(e.max_rel_magnitude, r.bound_rel_magnitude) << " | "
              << with_bound(e.max_rel_error, r.bound_rel_error) << " | "
              << with_bound(e.max_abs_error, r.bound_abs_error) << " | "
              << with_bound(e.max_abs_error / r.field_max, r.bound_abs_error / r.field_max) << " | " << e.zeroed
              << " | " << num(r.encode_mvps) << " | " << num(r.decode_mvps) << " |\n";
  }
}

std::string csv_quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

void write_csv(const std::vector<Row>& rows, const std::string& path) {
  std::ofstream o(path);
  if (!o) throw std::runtime_error("cannot write the CSV " + path);
  o << "field,method,mode,budget,bits_per_vector,max_angle_deg,mean_angle_deg,max_angle_big_deg,max_rel_magnitude,"
       "max_rel_error,max_abs_error,field_max_magnitude,max_abs_error_rel_field,zeroed,zeros_not_kept,"
       "encode_mvps,decode_mvps,bound_angle_deg,bound_rel_magnitude,bound_abs_error,bound_rel_error,"
       "zfp_tolerance,setting\n";
  for (const Row& r : rows) {
    const Errors& e = r.err;
    const double mean = e.angles ? e.sum_angle / double(e.angles) : 0;
    o << csv_quote(r.field) << ',' << r.method << ',' << csv_quote(r.mode) << ',' << r.budget << ','
      << num(r.bits, 9) << ',' << num(normpack::degrees(e.max_angle), 9) << ','
      << num(normpack::degrees(mean), 9) << ',' << num(normpack::degrees(e.max_angle_big), 9) << ','
      << num(e.max_rel_magnitude, 9) << ',' << num(e.max_rel_error, 9) << ',' << num(e.max_abs_error, 9) << ','
      << num(r.field_max, 9) << ',' << num(e.max_abs_error / r.field_max, 9) << ',' << e.zeroed << ','
      << e.zeros_not_kept << ',' << num(r.encode_mvps, 6) << ',' << num(r.decode_mvps, 6) << ','
      << num(normpack::degrees(r.bound_angle), 9) << ',' << num(r.bound_rel_magnitude, 9) << ','
      << num(r.bound_abs_error, 9) << ',' << num(r.bound_rel_error, 9) << ',' << num(r.zfp_tolerance, 9) << ','
      << csv_quote(r.setting) << '\n';
  }
  if (!o.flush()) throw std::runtime_error("cannot write the CSV " + path);
}

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "Error: " << why
            << "\nusage: normpack_bench_vectors_zfp [--n N] [--mesh PATH] [--budgets B,B,...] [--reps R]"
               " [--modes M] [--table-free] [--csv PATH]\n";
  std::exit(1);
}

unsigned parse_unsigned(const std::string& flag, const std::string& s, unsigned lo, unsigned hi) {
  std::size_t used = 0;
  unsigned long v = 0;
  try {
    v = std::stoul(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || s.empty() || v < lo || v > hi)
    usage(flag + " takes a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", not '" + s +
          "'");
  return unsigned(v);
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 64;
  std::string mesh_path = NORMPACK_DEFAULT_MESH, csv_path;
  std::vector<unsigned> budgets{24, 32, 40};
  unsigned reps = 5, modes = 300;
  bool table_free = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--table-free") {
      table_free = true;
      continue;
    }
    if (i + 1 >= argc) usage(a + " needs a value");
    const std::string val = argv[++i];
    if (a == "--n") {
      n = parse_unsigned(a, val, 4, 512);
    } else if (a == "--mesh") {
      mesh_path = val;
    } else if (a == "--csv") {
      csv_path = val;
    } else if (a == "--reps") {
      reps = parse_unsigned(a, val, 1, 1000);
    } else if (a == "--modes") {
      modes = parse_unsigned(a, val, 1, 100000);
    } else if (a == "--budgets") {
      budgets.clear();
      std::stringstream ss(val);
      for (std::string b; std::getline(ss, b, ',');) budgets.push_back(parse_unsigned(a, b, 12, 60));
    } else {
      usage("unknown option '" + a + "'");
    }
  }
  try {
    normpack::set_batch_threads(1);
    std::vector<Field> fields;
    fields.push_back(abc_flow(n));
    fields.push_back(turbulence(n, modes, 27));
    fields.push_back(mesh_field(mesh_path));

    std::map<std::string, std::unique_ptr<normpack::VectorCodec>> cache;
    std::vector<Row> rows;
    for (const Field& f : fields) {
      const double mx = field_max_magnitude(f);
      const auto range = normpack::magnitude_range(f.v);
      if (!range) throw std::runtime_error(f.name + " has no non-zero vector");
      std::cerr << f.name << ": " << f.v.size() << " vectors, magnitudes " << range->first << " to " << range->second
                << "\n";
      for (unsigned b : budgets) {
        const auto t0 = std::chrono::steady_clock::now();
        for (Mode m : {Mode::angle_rel_magnitude, Mode::abs_error, Mode::rel_error})
          rows.push_back(normpack_row(f, mx, range->first, b, m, reps, table_free, cache));
        const auto t1 = std::chrono::steady_clock::now();
        rows.push_back(zfp_row(f, mx, b, true, reps));
        rows.push_back(zfp_row(f, mx, b, false, reps));
        const auto t2 = std::chrono::steady_clock::now();
        std::cerr << "  " << b << " bits: normpack " << std::chrono::duration<double>(t1 - t0).count() << " s, zfp "
                  << std::chrono::duration<double>(t2 - t1).count() << " s\n";
      }
    }
    std::cout << "Grids " << n << "^3, one thread, best of " << reps << " runs; bounds in parentheses are normpack's"
              << " certified ones.\n\n";
    print_markdown(rows);
    if (!csv_path.empty()) write_csv(rows, csv_path);
  } catch (const std::exception& e) {
    std::cerr << "Error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
