// Generator of src/codecs/own/table_lattice-115_16.inc, the table method's
// optimised 16-bit table (base lattice-115; docs/bounds.md, issue 7).
// Not part of the build. From the project root, with build-dense built:
//
//   g++ -O3 -std=c++20 -ffp-contract=off -Iinclude -Isrc scripts/optimize_table.cpp \
//       build-dense/src/libnormpack.a -ltbb -lqhull_r -lhwy -lhealpix_cxx -o /tmp/optimize_table
//   /tmp/optimize_table 14 400 src/codecs/own/table_lattice-115_16.inc   # about 3 minutes on one core
//
// 1. The 65,090 points of dense lattice-115 at 16 bits (d = 24), in code order.
// 2. 446 points inserted at the circumcentres of the hull triangles with the
//    largest circumradii, up to 200 a batch (none next to another of the batch),
//    the hull rebuilt after each batch: 65,536 points.
// 3. Rounds of L-BFGS on (1/k) log sum_t exp(k u_t / s), u_t = 1 - cos R_t over
//    the hull triangles t (fixed during a round; s = 4e-5 about the largest
//    u), points free in R^3 and normalised inside the objective; k grows from
//    100 to 50000 over the rounds, the hull is rebuilt between rounds.
// 4. Each point stored as two 24-bit octahedral coordinates (docs/codes.md);
//    the stored set is certified through Qhull after each round (the printed
//    "quantised ... certified" figure is what the codec's error_bound() gives).
// Single-threaded apart from Qhull certification: the output is a function of
// the inputs and of this machine's libm (exp, log), so it reproduces here; the
// shipped file, not this program, defines the codec.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <string>
#include <vector>
#include <chrono>
#include "normpack/codec.hpp"
#include "normpack/research/hull.hpp"
#include "normpack/research/hull_certificate.hpp"
using namespace normpack;
using Tri = std::array<std::uint32_t, 3>;
static double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

static std::vector<Tri> hull(const std::vector<Vec3>& p) {
  auto loops = convex_hull(p, HullFacets::triangulated);
  std::vector<Tri> t; t.reserve(loops.size());
  for (auto& l : loops) t.push_back({l[0], l[1], l[2]});
  return t;
}
static double uval(Vec3 a, Vec3 b, Vec3 c) {  // 1 - cos R
  Vec3 n = cross(b - a, c - a);
  double nn = norm(n);
  return 1 - dot(n, a) / nn;
}
static double Rdeg(double u) { return std::acos(1 - u) * 180 / M_PI; }

struct Opt {
  std::vector<Tri> tris;
  double s = 4e-5, k = 100;
  // f and gradient wrt x (unnormalised)
  double eval(const std::vector<double>& x, std::vector<double>& g, double* umax_out = nullptr) const {
    size_t n = x.size() / 3;
    std::vector<Vec3> p(n);
    std::vector<double> inv(n);
    for (size_t i = 0; i < n; ++i) {
      Vec3 v{x[3 * i], x[3 * i + 1], x[3 * i + 2]};
      double l = norm(v); inv[i] = 1 / l; p[i] = v * (1 / l);
    }
    std::vector<double> z(tris.size());
    double zmax = -1e300, umax = 0;
    for (size_t t = 0; t < tris.size(); ++t) {
      const auto& T = tris[t];
      double u = uval(p[T[0]], p[T[1]], p[T[2]]);
      umax = std::max(umax, u);
      z[t] = k * u / s; zmax = std::max(zmax, z[t]);
    }
    double sum = 0;
    for (double& v : z) { v = std::exp(v - zmax); sum += v; }
    double f = (zmax + std::log(sum)) / k;
    std::vector<Vec3> gp(n, Vec3{0, 0, 0});
    for (size_t t = 0; t < tris.size(); ++t) {
      double w = z[t] / sum;
      if (w < 1e-30) continue;
      const auto& T = tris[t];
      Vec3 a = p[T[0]], b = p[T[1]], c = p[T[2]];
      Vec3 nv = cross(b - a, c - a);
      double nn = norm(nv);
      double h = dot(nv, a) / nn;
      // dh/da = (b x c)/|n| - h/|n|^2 ((b-c) x n)
      double coef = -w / s;  // df/dh
      double q = h / (nn * nn);
      gp[T[0]] = gp[T[0]] + coef * (cross(b, c) * (1 / nn) - q * cross(b - c, nv));
      gp[T[1]] = gp[T[1]] + coef * (cross(c, a) * (1 / nn) - q * cross(c - a, nv));
      gp[T[2]] = gp[T[2]] + coef * (cross(a, b) * (1 / nn) - q * cross(a - b, nv));
    }
    g.assign(x.size(), 0);
    for (size_t i = 0; i < n; ++i) {
      Vec3 gt = (gp[i] - dot(gp[i], p[i]) * p[i]) * inv[i];
      g[3 * i] = gt.x; g[3 * i + 1] = gt.y; g[3 * i + 2] = gt.z;
    }
    if (umax_out) *umax_out = umax;
    return f;
  }
};

static double dotv(const std::vector<double>& a, const std::vector<double>& b) { double s = 0; for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i]; return s; }

static void lbfgs(Opt& o, std::vector<double>& x, int iters) {
  const int m = 10;
  std::vector<std::vector<double>> S, Y;
  std::vector<double> g, gn, d(x.size()), xn(x.size());
  double umax;
  double f = o.eval(x, g, &umax);
  double step0 = 1e-3 * 0.0086 / std::sqrt(dotv(g, g) / (x.size() / 3));
  for (int it = 0; it < iters; ++it) {
    // two-loop
    d = g;
    std::vector<double> al(S.size());
    for (int i = (int)S.size() - 1; i >= 0; --i) { double r = 1 / dotv(Y[i], S[i]); al[i] = r * dotv(S[i], d); for (size_t j = 0; j < d.size(); ++j) d[j] -= al[i] * Y[i][j]; }
    double gam = S.empty() ? step0 : dotv(S.back(), Y.back()) / dotv(Y.back(), Y.back());
    for (double& v : d) v *= gam;
    for (size_t i = 0; i < S.size(); ++i) { double r = 1 / dotv(Y[i], S[i]); double be = r * dotv(Y[i], d); for (size_t j = 0; j < d.size(); ++j) d[j] += S[i][j] * (al[i] - be); }
    double gd = dotv(g, d);
    if (gd <= 0) { S.clear(); Y.clear(); d = g; for (double& v : d) v *= step0; gd = dotv(g, d); }
    double a = 1, fn = 0, un;
    bool ok = false;
    for (int ls = 0; ls < 30; ++ls) {
      for (size_t j = 0; j < x.size(); ++j) xn[j] = x[j] - a * d[j];
      fn = o.eval(xn, gn, &un);
      if (fn <= f - 1e-4 * a * gd) { ok = true; break; }
      a *= 0.5;
    }
    if (!ok) { if (S.empty()) break; S.clear(); Y.clear(); continue; }
    std::vector<double> sv(x.size()), yv(x.size());
    for (size_t j = 0; j < x.size(); ++j) { sv[j] = xn[j] - x[j]; yv[j] = gn[j] - g[j]; }
    if (dotv(sv, yv) > 1e-30) { S.push_back(sv); Y.push_back(yv); if ((int)S.size() > m) { S.erase(S.begin()); Y.erase(Y.begin()); } }
    x.swap(xn); g.swap(gn); f = fn; umax = un;
  }
  // renormalise
  for (size_t i = 0; i < x.size() / 3; ++i) { double l = std::sqrt(x[3*i]*x[3*i]+x[3*i+1]*x[3*i+1]+x[3*i+2]*x[3*i+2]); for (int c = 0; c < 3; ++c) x[3*i+c] /= l; }
}

static std::vector<Vec3> tovec(const std::vector<double>& x) { std::vector<Vec3> p(x.size()/3); for (size_t i=0;i<p.size();++i) p[i]=Vec3{x[3*i],x[3*i+1],x[3*i+2]}; return p; }

static double maxu(const std::vector<Vec3>& p, const std::vector<Tri>& t, size_t* worst = nullptr) {
  double m = 0; for (size_t i = 0; i < t.size(); ++i) { double u = uval(p[t[i][0]], p[t[i][1]], p[t[i][2]]); if (u > m) { m = u; if (worst) *worst = i; } } return m;
}


static std::uint64_t oct_pack(Vec3 p) {
  double l1 = std::fabs(p.x) + std::fabs(p.y) + std::fabs(p.z);
  double u = p.x / l1, v = p.y / l1;
  if (p.z < 0) { double uu = (1 - std::fabs(v)) * (u >= 0 ? 1 : -1), vv = (1 - std::fabs(u)) * (v >= 0 ? 1 : -1); u = uu; v = vv; }
  auto q = [](double t) { long long i = std::llround((t + 1) * 8388608.0); return (std::uint64_t)std::clamp(i, 0LL, 16777215LL); };
  return (q(u) << 24) | q(v);
}
static Vec3 oct_unpack(std::uint64_t w) {
  double u = (double)(w >> 24) * 0x1p-23 - 1, v = (double)(w & 0xFFFFFF) * 0x1p-23 - 1;
  double z = 1 - std::fabs(u) - std::fabs(v);
  if (z < 0) { double uu = (1 - std::fabs(v)) * (u >= 0 ? 1 : -1), vv = (1 - std::fabs(u)) * (v >= 0 ? 1 : -1); u = uu; v = vv; }
  return normalized(Vec3{u, v, z});
}
int main(int argc, char** argv) {
  unsigned N = 65536;
  int rounds = argc > 1 ? atoi(argv[1]) : 14;
  int iters = argc > 2 ? atoi(argv[2]) : 400;
  const char* out = argc > 3 ? argv[3] : "table_lattice-115_16.inc";
  double t0 = now();
  auto codec = make_codec({"dense-barycentric", "lattice-115", 16});
  std::vector<Vec3> p;
  for (std::uint32_t c = 0; c < 65536; ++c) if (codec->is_valid(c)) p.push_back(codec->direction(c));
  std::printf("lattice %zu points, %.2fs\n", p.size(), now() - t0);
  auto tris = hull(p);
  std::printf("hull %zu tris max %.6f deg %.2fs\n", tris.size(), Rdeg(maxu(p, tris)), now() - t0);
  // insertion
  while (p.size() < N) {
    std::vector<std::pair<double, size_t>> r(tris.size());
    for (size_t i = 0; i < tris.size(); ++i) r[i] = {uval(p[tris[i][0]], p[tris[i][1]], p[tris[i][2]]), i};
    std::sort(r.begin(), r.end(), std::greater<>());
    std::vector<std::vector<std::uint32_t>> vt(p.size());
    for (size_t i = 0; i < tris.size(); ++i) for (auto v : tris[i]) vt[v].push_back(i);
    std::vector<char> blocked(p.size(), 0);
    size_t added = 0, want = std::min<size_t>(N - p.size(), 200);
    for (auto& [u, i] : r) {
      if (added == want) break;
      auto& T = tris[i];
      if (blocked[T[0]] || blocked[T[1]] || blocked[T[2]]) continue;
      Vec3 a = p[T[0]], b = p[T[1]], c = p[T[2]];
      Vec3 n = cross(b - a, c - a); n = n * (1 / norm(n));
      for (auto v : T) for (auto tt : vt[v]) for (auto w : tris[tt]) { blocked[w] = 1; for (auto t2 : vt[w]) for (auto w2 : tris[t2]) blocked[w2] = 1; }
      p.push_back(n); ++added;
    }
    tris = hull(p);
    std::printf("inserted to %zu, max %.6f deg\n", p.size(), Rdeg(maxu(p, tris)));
  }
  std::vector<double> x(3 * p.size());
  for (size_t i = 0; i < p.size(); ++i) { x[3*i]=p[i].x; x[3*i+1]=p[i].y; x[3*i+2]=p[i].z; }
  Opt o; o.tris = tris;
  double ks[] = {100, 200, 400, 800, 1500, 3000, 5000, 8000, 12000, 20000, 30000, 50000};
  for (int r = 0; r < rounds; ++r) {
    o.k = ks[std::min(r, 11)];
    lbfgs(o, x, iters);
    p = tovec(x);
    double um = maxu(p, o.tris);
    o.tris = hull(p);
    auto hc = certify_directions(p);
    std::printf("round %d k %.0f fixed-topo max %.6f rehull max %.6f certified %.6f deg  %.1fs\n", r, o.k, Rdeg(um), Rdeg(maxu(p, o.tris)), hc.error_bound * 180 / M_PI, now() - t0);
    std::fflush(stdout);
    std::vector<std::uint64_t> packed(p.size());
    std::vector<Vec3> q(p.size());
    for (size_t i = 0; i < p.size(); ++i) { packed[i] = oct_pack(p[i]); q[i] = oct_unpack(packed[i]); }
    auto qc = certify_directions(q);
    std::printf("   quantised: unique %llu hull vertices %llu certified %.9f deg\n", (unsigned long long)qc.unique, (unsigned long long)qc.hull_vertices, qc.error_bound * 180 / M_PI);
    FILE* fo = std::fopen(out, "w");
    std::fprintf(fo, "// Generated by scripts/optimize_table.cpp (%d rounds of %d iterations; this is round %d):\n"
                     "// the table codec on lattice-115 at 16 bits, 65536 points, certified %.9f degrees.\n"
                     "// One word per code: two 24-bit octahedral coordinates (docs/codes.md). Do not edit.\n",
                 rounds, iters, r, qc.error_bound * 180 / M_PI);
    for (size_t i = 0; i < packed.size(); ++i) std::fprintf(fo, "0x%012llx,%s", (unsigned long long)packed[i], i % 8 == 7 ? "\n" : "");
    std::fclose(fo);
  }
}
