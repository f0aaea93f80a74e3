// Spherical covering optimizer: N unit vectors with a small covering radius.
//
// Problem. Minimize R(X) = max over directions u of min over x in X of
// angle(u, x), the radius of the largest empty cap. For a set that surrounds
// the origin the farthest directions are the circumcentres of the Delaunay
// triangles of X, which are the faces of its convex hull (Brown 1979, "Voronoi
// diagrams from convex hulls"), so R(X) = max over hull faces f of the
// spherical circumradius R_f. The hull is Qhull's (Barber, Dobkin and
// Huhdanpaa 1996), rebuilt for every trial set, so the triangulation follows
// the points. The problem and its best known answers are Hardin, Sloane and
// Smith's ("Spherical coverings", tables at neilsloane.com/coverings/; Conway
// and Sloane, "Sphere Packings, Lattices and Groups", ch. 1 and 2); the lower
// bound is Fejes Toth's (1943; "Lagerungen in der Ebene, auf der Kugel und im
// Raum", 1953), cos R <= cot(w)/sqrt(3), w = N pi / (6 (N - 2)).
//
// Method (the code below is normpack's own; the ideas are standard):
//
// 1. Start. Restart 0 takes the spherical Fibonacci (golden-angle) set; the
//    others take uniform random points (Gaussian triples normalized). Each
//    start is spread by 200 shrinking gradient steps on the Riesz s-energy
//    sum |x_i - x_j|^-s (s = 1, the Thomson problem, for restart 0; s drawn
//    in [0.5, 6] for the others, so that restarts fall into different basins;
//    cf. Hardin and Saff, "Discretizing manifolds via minimum energy points",
//    Notices AMS 2004). Without it the Fibonacci start for N = 12 ends in a
//    39.73-degree local optimum instead of the icosahedron's 37.38.
//
// 2. Minimax Lloyd steps. Every point moves to the centre of the smallest cap
//    that holds the vertices of its Voronoi cell (the circumcentres of its
//    incident hull faces). The old cells still cover the sphere and each is
//    inside the new cap of its point, whose radius is at most the old
//    covering radius, so R never increases. This is Lloyd's iteration with
//    the centroid replaced by the minimax (Chebyshev) centre, the variant for
//    covering rather than quantization problems (cf. Du, Faber and Gunzburger,
//    "Centroidal Voronoi tessellations", SIAM Review 1999, for the Lloyd
//    framework). The smallest cap of a cell's few vertices is found exactly,
//    from every pair and triple of them. Steps stop when R stalls.
//
// 3. Smoothed minimax descent. R is not smooth (a max), so the descent works
//    on its log-sum-exp smoothing L_k = (1/k) log sum_f exp(k R_f), which is
//    within (log F)/k of R, with k raised in stages from 30/R to 1e6/R. The
//    gradient of each R_f with respect to its three vertices is exact: with
//    m = (b - a) x (c - a), cos R_f = det(a, b, c) / |m| and
//    d cos R_f / d a = (b x c - cos R_f ((b - c) x m/|m|)) / |m| (cyclically
//    for b and c), projected onto the tangent plane of each vertex. Each
//    stage (k = 30/R, 120/R, ..., 1e6/R, R the radius at the start of the
//    descent) runs L-BFGS (Nocedal and Wright, "Numerical Optimization",
//    algorithm 7.4; memory 8) with Armijo backtracking on the unnormalized
//    points, whose directions alone set L_k, until the step gains less than
//    1e-13 relative three times or its share of the hull budget
//    (`iterations`) is spent. Every trial set gets a new hull and so a new
//    triangulation. R_f are continuous across Delaunay flips (the four points
//    are then cocircular), so L_k is continuous too. The best true R met on
//    the way is kept.
//
// 4. Basin hopping. From the best set of a restart, every point is displaced
//    by a random tangent vector of size about s R (s drawn in [0.04, 0.3]),
//    and steps 2 and 3 run again; the result replaces the best when smaller.
//
// 5. Restarts run in parallel (TBB); each has its own random stream derived
//    from (seed, restart index) by SplitMix64, and the best set is chosen by
//    (radius, restart index), so the answer does not depend on scheduling.
//    Random numbers are made here from mt19937_64's integers (Box-Muller), not
//    with std::normal_distribution, so they are the same on every platform.
#include "normpack/research/covering.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "normpack/research/hull.hpp"
#include "normpack/research/polyhedron.hpp"

namespace normpack {
namespace {

// The Delaunay triangulation of a trial set and its circumradii.
struct Hull {
  std::vector<Triangle> faces;
  std::vector<double> radius;  // spherical circumradius of each face, radians
  double rmax = 0;
  bool ok = false;             // false: Qhull failed, a point is not a vertex, or the origin is outside
};

Hull evaluate(const std::vector<Vec3>& x) {
  Hull h;
  std::vector<std::vector<std::uint32_t>> loops;
  try {
    loops = convex_hull(x, HullFacets::triangulated);
  } catch (const std::runtime_error&) {
    return h;
  }
  if (loops.size() != 2 * x.size() - 4) return h;  // some point is not a hull vertex
  h.faces.reserve(loops.size());
  h.radius.reserve(loops.size());
  for (const auto& loop : loops) {
    const Vec3 a = x[loop[0]], b = x[loop[1]], c = x[loop[2]];
    const Vec3 m = cross(b - a, c - a);
    const double mn = norm(m);
    const double cos_r = dot(a, m) / mn;
    if (!(cos_r > 0)) return h;  // the origin is not inside this face's plane
    const double sin_r = norm(a - b) * norm(b - c) * norm(c - a) / (2 * mn);
    const double r = std::atan2(sin_r, cos_r);
    h.faces.push_back({loop[0], loop[1], loop[2]});
    h.radius.push_back(r);
    h.rmax = std::max(h.rmax, r);
  }
  h.ok = true;
  return h;
}

// L_k = rmax + (1/k) log sum exp(k (R_f - rmax)), and the softmax weights.
double smoothed(const Hull& h, double k, std::vector<double>* weights = nullptr) {
  double sum = 0;
  if (weights) weights->resize(h.radius.size());
  for (std::size_t f = 0; f < h.radius.size(); ++f) {
    const double e = std::exp(k * (h.radius[f] - h.rmax));
    sum += e;
    if (weights) (*weights)[f] = e;
  }
  if (weights)
    for (double& w : *weights) w /= sum;
  return h.rmax + std::log(sum) / k;
}

// Tangent gradient of L_k at x (one vector per point).
void gradient(const std::vector<Vec3>& x, const Hull& h, double k, std::vector<Vec3>& g) {
  std::vector<double> w;
  smoothed(h, k, &w);
  g.assign(x.size(), Vec3{});
  for (std::size_t f = 0; f < h.faces.size(); ++f) {
    if (w[f] < 1e-300) continue;
    const auto [ia, ib, ic] = h.faces[f];
    const Vec3 a = x[ia], b = x[ib], c = x[ic];
    const Vec3 m = cross(b - a, c - a);
    const double mn = norm(m);
    const Vec3 n = (1.0 / mn) * m;
    const double cos_r = dot(a, n);
    const double sin_r = std::sin(h.radius[f]);
    // dR = -dcos / sin R
    const double s = -w[f] / (sin_r * mn);
    g[ia] = g[ia] + s * (cross(b, c) - cos_r * cross(b - c, n));
    g[ib] = g[ib] + s * (cross(c, a) - cos_r * cross(c - a, n));
    g[ic] = g[ic] + s * (cross(a, b) - cos_r * cross(a - b, n));
  }
  for (std::size_t i = 0; i < x.size(); ++i) g[i] = g[i] - dot(g[i], x[i]) * x[i];
}

// Centre of the smallest cap holding `pts` (a few directions inside some open
// hemisphere), exactly: the best of the caps through two or three of them
// that hold all. Returns the centre; `cos_radius` gets the cosine of its radius.
Vec3 smallest_cap(const std::vector<Vec3>& pts, double& cos_radius) {
  Vec3 best = pts[0];
  double best_cos = -2;
  auto consider = [&](Vec3 c, double cos_r) {
    if (cos_r <= best_cos) return;
    for (const Vec3& p : pts)
      if (dot(c, p) < cos_r - 1e-13) return;
    best = c;
    best_cos = cos_r;
  };
  const std::size_t k = pts.size();
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = i + 1; j < k; ++j) {
      const Vec3 c = normalized(pts[i] + pts[j]);
      consider(c, dot(c, pts[i]));
      for (std::size_t l = j + 1; l < k; ++l) {
        Vec3 m = cross(pts[j] - pts[i], pts[l] - pts[i]);
        const double mn = norm(m);
        if (!(mn > 1e-300)) continue;
        m = (1.0 / mn) * m;
        if (dot(m, pts[i]) < 0) m = -m;
        consider(m, dot(m, pts[i]));
      }
    }
  cos_radius = best_cos;
  return best;
}

// One minimax Lloyd step: every point to the smallest cap of its Voronoi vertices.
std::vector<Vec3> lloyd_step(const std::vector<Vec3>& x, const Hull& h) {
  std::vector<std::vector<Vec3>> cell(x.size());
  for (const Triangle& t : h.faces) {
    const Vec3 n = face_normal(x[t[0]], x[t[1]], x[t[2]]);
    for (std::uint32_t i : t) cell[i].push_back(n);
  }
  std::vector<Vec3> y(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    double cos_r;
    y[i] = smallest_cap(cell[i], cos_r);
  }
  return y;
}

// Random numbers that are the same on every platform.
struct Random {
  std::mt19937_64 engine;
  explicit Random(std::uint64_t seed) : engine(seed) {}
  double uniform() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() {
    const double u = 1.0 - uniform(), v = uniform();  // u in (0, 1]
    return std::sqrt(-2 * std::log(u)) * std::cos(2 * kPi * v);
  }
  Vec3 unit() {
    for (;;) {
      const Vec3 v{normal(), normal(), normal()};
      const double n = norm(v);
      if (n > 1e-6) return (1.0 / n) * v;
    }
  }
};

std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

struct Best {
  std::vector<Vec3> x;
  double r = std::numeric_limits<double>::infinity();
  void offer(const std::vector<Vec3>& y, double ry) {
    if (ry < r) {
      x = y;
      r = ry;
    }
  }
};

// Spreads x by descending the Riesz s-energy sum |x_i - x_j|^-s: 200
// normalized gradient steps whose largest move shrinks geometrically from a
// fifth of the typical spacing to a thousandth of it.
void repel(std::vector<Vec3>& x, double s) {
  const std::size_t n = x.size();
  const double spacing = std::sqrt(4 * kPi / static_cast<double>(n));
  std::vector<Vec3> force(n);
  const int steps = 200;
  for (int step = 0; step < steps; ++step) {
    std::fill(force.begin(), force.end(), Vec3{});
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        const Vec3 d = x[i] - x[j];
        const double r2 = std::max(dot(d, d), 1e-300);
        const Vec3 f = std::pow(r2, -(s + 2) / 2) * d;
        force[i] = force[i] + f;
        force[j] = force[j] - f;
      }
    double fmax = 0;
    for (std::size_t i = 0; i < n; ++i) {
      force[i] = force[i] - dot(force[i], x[i]) * x[i];
      fmax = std::max(fmax, norm(force[i]));
    }
    if (!(fmax > 0)) return;
    const double move = spacing * 0.2 * std::pow(0.005, static_cast<double>(step) / (steps - 1));
    for (std::size_t i = 0; i < n; ++i) x[i] = normalized(x[i] + (move / fmax) * force[i]);
  }
}

// Steps 2 and 3 from x; returns the best set met on the way.
Best local_search(std::vector<Vec3> x, unsigned iterations, std::uint64_t& hulls) {
  Best best;
  Hull h = evaluate(x);
  ++hulls;
  if (!h.ok) return best;
  best.offer(x, h.rmax);

  // Minimax Lloyd steps while they help.
  for (int step = 0, stall = 0; step < 200 && stall < 5; ++step) {
    std::vector<Vec3> y = lloyd_step(x, h);
    Hull hy = evaluate(y);
    ++hulls;
    if (!hy.ok) break;
    stall = hy.rmax < h.rmax * (1 - 1e-6) ? 0 : stall + 1;
    x = std::move(y);
    h = std::move(hy);
    best.offer(x, h.rmax);
  }

  // Smoothed minimax descent: L-BFGS on L_k, k sharpened in stages.
  const std::size_t n = x.size();
  const double r0 = h.rmax;
  const double k_first = 30 / r0, k_last = 1e6 / r0, k_factor = 4;
  int stages = 1;
  for (double k = k_first; k < k_last; k *= k_factor) ++stages;
  unsigned budget = iterations;  // hull evaluations left
  for (double k = k_first; k <= k_last * 1.0001 && budget > 0; k *= k_factor, --stages) {
    const unsigned stage_budget = std::max(1u, budget / static_cast<unsigned>(std::max(1, stages)));
    unsigned used = 0;
    // Points as unnormalized vectors y (L_k depends on their directions only);
    // the gradient with respect to y_i is the tangent gradient over |y_i|.
    std::vector<Vec3> yv = x, g;
    auto grad_y = [&](const std::vector<Vec3>& pts, const std::vector<Vec3>& unit, const Hull& hh,
                      std::vector<Vec3>& out) {
      gradient(unit, hh, k, out);
      for (std::size_t i = 0; i < n; ++i) out[i] = (1.0 / norm(pts[i])) * out[i];
    };
    double L = smoothed(h, k);
    grad_y(yv, x, h, g);
    std::vector<std::vector<Vec3>> mem_s, mem_y;
    std::vector<double> mem_rho;
    auto flat_dot = [n](const std::vector<Vec3>& u, const std::vector<Vec3>& v) {
      double t = 0;
      for (std::size_t i = 0; i < n; ++i) t += dot(u[i], v[i]);
      return t;
    };
    int small_steps = 0;
    while (used < stage_budget) {
      // Two-loop recursion: d = -H g.
      std::vector<Vec3> d = g;
      std::vector<double> alpha(mem_s.size());
      for (std::size_t j = mem_s.size(); j-- > 0;) {
        alpha[j] = mem_rho[j] * flat_dot(mem_s[j], d);
        for (std::size_t i = 0; i < n; ++i) d[i] = d[i] - alpha[j] * mem_y[j][i];
      }
      double gamma = 0;
      if (!mem_s.empty()) {
        gamma = flat_dot(mem_s.back(), mem_y.back()) / flat_dot(mem_y.back(), mem_y.back());
      } else {
        double gmax = 0;
        for (const Vec3& v : g) gmax = std::max(gmax, norm(v));
        if (!(gmax > 0)) break;
        gamma = std::min(0.02 * r0, 0.5 / k) / gmax;  // first step: a small move
      }
      for (Vec3& v : d) v = gamma * v;
      for (std::size_t j = 0; j < mem_s.size(); ++j) {
        const double beta = mem_rho[j] * flat_dot(mem_y[j], d);
        for (std::size_t i = 0; i < n; ++i) d[i] = d[i] + (alpha[j] - beta) * mem_s[j][i];
      }
      for (Vec3& v : d) v = -v;
      double slope = flat_dot(g, d);
      if (!(slope < 0)) {
        mem_s.clear(), mem_y.clear(), mem_rho.clear();
        continue;
      }
      // Armijo backtracking; no point moves more than a quarter of the radius.
      double dmax = 0;
      for (const Vec3& v : d) dmax = std::max(dmax, norm(v));
      double t = std::min(1.0, 0.25 * r0 / dmax);
      bool accepted = false;
      std::vector<Vec3> ytrial(n), xtrial(n);
      Hull ht;
      double Lt = 0;
      for (int tries = 0; tries < 30 && used < stage_budget; ++tries, t *= 0.5) {
        for (std::size_t i = 0; i < n; ++i) {
          ytrial[i] = yv[i] + t * d[i];
          xtrial[i] = normalized(ytrial[i]);
        }
        ht = evaluate(xtrial);
        ++used;
        ++hulls;
        if (!ht.ok) continue;
        Lt = smoothed(ht, k);
        if (Lt <= L + 1e-4 * t * slope) {
          accepted = true;
          break;
        }
      }
      if (!accepted) break;
      std::vector<Vec3> gt(n);
      grad_y(ytrial, xtrial, ht, gt);
      std::vector<Vec3> sv(n), dv(n);
      for (std::size_t i = 0; i < n; ++i) {
        sv[i] = ytrial[i] - yv[i];
        dv[i] = gt[i] - g[i];
      }
      const double sy = flat_dot(sv, dv);
      if (sy > 1e-12 * std::sqrt(flat_dot(sv, sv) * flat_dot(dv, dv))) {
        if (mem_s.size() == 8) {
          mem_s.erase(mem_s.begin()), mem_y.erase(mem_y.begin()), mem_rho.erase(mem_rho.begin());
        }
        mem_s.push_back(std::move(sv));
        mem_y.push_back(std::move(dv));
        mem_rho.push_back(1 / sy);
      }
      small_steps = (L - Lt) < 1e-13 * L ? small_steps + 1 : 0;
      yv = std::move(ytrial);
      x = std::move(xtrial);
      h = std::move(ht);
      g = std::move(gt);
      L = Lt;
      best.offer(x, h.rmax);
      if (small_steps >= 3) break;
    }
    budget -= std::min(budget, used);
    for (Vec3& v : x) v = normalized(v);
  }
  return best;
}

}  // namespace

std::vector<Vec3> spherical_fibonacci(std::size_t n) {
  std::vector<Vec3> x(n);
  const double golden = kPi * (3 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1 - (2.0 * static_cast<double>(i) + 1) / static_cast<double>(n);
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    const double phi = golden * static_cast<double>(i);
    x[i] = normalized(Vec3{r * std::cos(phi), r * std::sin(phi), z});
  }
  return x;
}

double fejes_toth_bound(std::uint64_t n) {
  if (n < 3) throw std::invalid_argument("fejes_toth_bound: needs n >= 3, not " + std::to_string(n));
  const double nd = static_cast<double>(n);
  const double w = nd * kPi / (6 * (nd - 2));
  const double c = std::cos(w) / std::sin(w) / std::sqrt(3.0);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

double covering_radius(const std::vector<Vec3>& points) {
  if (points.size() < 4)
    throw std::invalid_argument("covering_radius: needs at least 4 points, has " + std::to_string(points.size()));
  Polyhedron p;
  try {
    p = hull_polyhedron("covering", points);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(std::string("covering_radius: ") + e.what());
  }
  for (std::size_t f = 0; f < p.faces.size(); ++f) {
    const auto [a, b, c] = p.faces[f];
    if (!(triple(p.vertices[a], p.vertices[b], p.vertices[c]) > 0))
      throw std::invalid_argument("covering_radius: the points leave a hemisphere empty (hull face " +
                                  std::to_string(f) + " does not face away from the origin)");
  }
  return max_spherical_circumradius(p);
}

double general_position_margin(const std::vector<Vec3>& points) {
  covering_radius(points);  // the preconditions
  const Polyhedron p = hull_polyhedron("covering", points);
  double margin = std::numeric_limits<double>::infinity();
  for (const Triangle& t : p.faces) {
    const Vec3 n = face_normal(p.vertices[t[0]], p.vertices[t[1]], p.vertices[t[2]]);
    const double offset = dot(n, p.vertices[t[0]]);
    for (std::uint32_t i = 0; i < p.vertices.size(); ++i)
      if (i != t[0] && i != t[1] && i != t[2]) margin = std::min(margin, offset - dot(n, p.vertices[i]));
  }
  return margin;
}

CoveringResult optimize_covering(std::size_t n, const CoveringOptions& options) {
  if (n < 4) throw std::invalid_argument("optimize_covering: needs n >= 4, not " + std::to_string(n));
  const unsigned restarts = std::max(1u, options.restarts);
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto out_of_time = [&] {
    return options.seconds > 0 &&
           std::chrono::duration<double>(Clock::now() - start).count() >= options.seconds;
  };

  std::vector<Best> results(restarts);
  std::vector<char> finished(restarts, 0);
  std::atomic<std::uint64_t> hulls{0};
  auto run_restart = [&](unsigned r) {
    if (out_of_time()) return;
    Random rng(splitmix64(options.seed ^ splitmix64(r)));
    std::vector<Vec3> x0;
    if (r == 0) {
      x0 = spherical_fibonacci(n);
    } else {
      x0.resize(n);
      for (Vec3& v : x0) v = rng.unit();
    }
    repel(x0, r == 0 ? 1.0 : 0.5 + 5.5 * rng.uniform());
    std::uint64_t count = 0;
    Best best = local_search(x0, options.iterations, count);
    for (unsigned hop = 0; hop < options.hops && best.r < kPi && !out_of_time(); ++hop) {
      const double size = (0.04 + 0.26 * rng.uniform()) * best.r;
      std::vector<Vec3> y = best.x;
      for (Vec3& v : y) {
        const Vec3 d = rng.unit();
        v = normalized(v + size * (d - dot(d, v) * v));
      }
      const Best trial = local_search(y, options.iterations, count);
      best.offer(trial.x, trial.r);
    }
    hulls += count;
    results[r] = std::move(best);
    finished[r] = 1;
  };
  auto run_all = [&] {
    tbb::parallel_for(0u, restarts, [&](unsigned r) { run_restart(r); });
  };
  if (options.threads > kMaxCoveringThreads) throw std::invalid_argument("covering: threads must be at most " + std::to_string(kMaxCoveringThreads));
  if (options.threads > 0) tbb::task_arena(static_cast<int>(options.threads)).execute(run_all);
  else run_all();

  CoveringResult result;
  for (unsigned r = 0; r < restarts; ++r) {
    if (!finished[r]) continue;
    ++result.restarts_run;
    if (!results[r].x.empty() && (result.points.empty() || results[r].r < result.radius)) {
      result.points = results[r].x;
      result.radius = results[r].r;
      result.best_restart = r;
    }
  }
  if (result.points.empty()) throw std::runtime_error("optimize_covering: no restart finished within the time budget");
  result.radius = covering_radius(result.points);
  result.hulls = hulls;
  return result;
}

}  // namespace normpack
