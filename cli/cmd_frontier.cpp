// normpack frontier: for every bit budget, normpack's best certified bound
// (table-free and with a table), Fejes Toth's floor, and the bounds of the
// usual table-free codecs; --recompute re-certifies every candidate and
// writes the table that src/codecs/frontier.cpp compiles in.
#include <png.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <sstream>

#include <CLI/CLI.hpp>

#include "exit_codes.hpp"
#include "file_io.hpp"
#include "json_output.hpp"
#include "normpack/codec.hpp"
#include "normpack/frontier.hpp"
#include "normpack/research/frontier.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/research/certificate.hpp"
#include "normpack/research/covering.hpp"
#include "normpack/research/dense.hpp"
#include "normpack/research/hull.hpp"
#include "normpack/research/hull_certificate.hpp"

namespace normpack::cli {
namespace {

// The comparison codecs of the plot, when registered.
const char* const kReferences[] = {"fibonacci", "octahedral-precise", "octahedral"};

bool registered(const std::string& m) {
  for (const auto& i : codec_methods())
    if (i.name == m) return true;
  return false;
}

double floor_rad(unsigned bits) { return fejes_toth_bound(std::uint64_t{1} << bits); }

// ---- recompute ----------------------------------------------------------------

struct Certified {
  CodecSpec spec;
  double error_bound;  // radians, certified
  bool table_free;
  std::uint32_t worst_face = Certificate::kNoFace;
};

std::optional<Certified> certify(const CodecSpec& s) {
  try {
    const auto c = make_codec(s);
    if (s.method == "dense-barycentric") {
      // The codec's bound is certify_barycentric at its frequency
      // (tests/codecs/test_dense.cpp); computed here directly for the worst face.
      const Polyhedron base = make_polyhedron(s.base);
      const Certificate cert = certify_barycentric(base, *dense_frequency_for_bits(base.faces.size(), s.bits));
      return Certified{s, cert.error_bound, true, cert.worst_face};
    }
    return Certified{s, c->error_bound(), s.method != "geodesic" && s.method != "subdivision" && s.method != "table"};
  } catch (const std::exception&) {
    return std::nullopt;  // the base does not fit this budget, or no bound there
  }
}

std::string row(const FrontierEntry& e) {
  char buf[256];
  if (e.worst_face != Certificate::kNoFace)
    std::snprintf(buf, sizeof buf, "{%u, \"%s\", \"%s\", %.17g, %s, %u},", e.bits, e.method, e.base, e.error_bound,
                  e.table_free ? "true" : "false", e.worst_face);
  else
    std::snprintf(buf, sizeof buf, "{%u, \"%s\", \"%s\", %.17g, %s},", e.bits, e.method, e.base, e.error_bound,
                  e.table_free ? "true" : "false");
  return buf;
}

// Every candidate up to `full_to` bits; above it, the `keep` bases of each
// method that did best (by error_bound * sqrt(codes)) at the previous budget, the
// stored tables, and the dense-barycentric bases named in `also` (bases with many faces fit only
// large budgets, so the ranking at small ones would drop them).
void recompute(unsigned from, unsigned to, unsigned full_to, unsigned keep, unsigned reference_to,
               const std::string& write, const std::vector<std::string>& also) {
  std::vector<std::string> rows, refs;
  std::map<std::string, std::vector<std::pair<double, std::string>>> ranking;  // method -> (score, base)
  for (unsigned b = from; b <= to; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<CodecSpec> todo;
    if (b <= full_to) {
      todo = frontier_candidates(b);
    } else {
      for (auto& [m, r] : ranking) {
        std::sort(r.begin(), r.end());
        for (std::size_t i = 0; i < r.size() && i < keep; ++i) todo.push_back({m, r[i].second, b});
      }
      // Stored tables exist for single budgets (none at the one before), so
      // the ranking never carries them: always try them (they refuse every
      // other budget at once).
      for (const CodecSpec& t : frontier_candidates(b))
        if (t.method == "table") todo.push_back(t);
      for (const std::string& a : also)
        if (std::none_of(todo.begin(), todo.end(),
                         [&](const CodecSpec& t) { return t.method == "dense-barycentric" && t.base == a; }))
          todo.push_back({"dense-barycentric", a, b});
    }
    std::map<std::string, std::vector<std::pair<double, std::string>>> next;
    std::optional<Certified> best_free, best_table;
    for (const CodecSpec& s : todo) {
      // Above 18 bits relaxing the geodesic table gains under 0.01% (19 bits:
      // 0.0031445 against 0.0031447 rad) for about a minute of certification
      // here and in tests/codecs/test_frontier.cpp; above 20 it is the dense lattice.
      if (s.method == "geodesic" && b > 18) continue;
      if (s.method == "subdivision" && b > 24) continue;
      const auto c = certify(s);
      if (!c) continue;
      next[s.method].push_back({c->error_bound * std::sqrt(std::ldexp(1.0, static_cast<int>(b))), s.base});
      auto& slot = c->table_free ? best_free : best_table;
      if (!slot || c->error_bound < slot->error_bound) slot = c;
    }
    for (auto& [m, r] : next) ranking[m] = r;
    for (const auto& c : {best_free, best_table}) {
      if (!c) continue;
      if (!c->table_free && best_free && best_free->error_bound <= c->error_bound) continue;
      rows.push_back(row({b, c->spec.method.c_str(), c->spec.base.c_str(), c->error_bound, c->table_free, c->worst_face}));
    }
    if (b <= reference_to)
      for (const char* m : kReferences)
        if (registered(m))
          if (const auto c = certify({m, "", b}))
            refs.push_back(row({b, m, "", c->error_bound, true}));
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "%u bits: %zu candidates, %.1f s; best table-free %s %.6f deg\n", b, todo.size(), sec,
                 best_free ? best_free->spec.base.c_str() : "-", best_free ? degrees(best_free->error_bound) : 0.0);
  }
  auto emit = [&](const std::string& path, const std::vector<std::string>& lines, const char* what) {
    std::ostringstream o;
    o << "// Generated by `normpack frontier --recompute --from " << from << " --to " << to << " --full-to " << full_to
      << " --keep " << keep << " --reference-to " << reference_to;
    for (const std::string& a : also) o << " --also " << a;
    o << " --write " << write << "`: " << what
      << ".\n// Do not edit by hand; tests/codecs/test_frontier.cpp re-certifies these rows.\n"
         "// {bits, method, base, error_bound, table_free[, worst_face]},\n";
    for (const auto& l : lines) o << l << '\n';
    const std::string text = std::move(o).str();
    write_file_atomic(path, text.data(), text.size());
  };
  if (write.empty()) {
    for (const auto& l : rows) std::printf("%s\n", l.c_str());
    for (const auto& l : refs) std::printf("%s\n", l.c_str());
    return;
  }
  emit(write + "/frontier_table.inc", rows,
       "certified bounds, per budget the best table-free codec and, where a table codec is better, the best table "
       "codec");
  emit(write + "/frontier_reference.inc", refs, "hull bounds of the comparison codecs");
}

// ---- base search -----------------------------------------------------------------

// A base of n points for the dense lattice at `bits`: a covering from
// optimize_covering, then a hill climb on the refined bound itself (the
// certified eps_max of the frequency-d lattice, d the largest that fits),
// moving one point at a time and keeping moves that lower it while the
// refinement stays convex. Deterministic for (n, bits, seed, steps).
struct Found {
  std::vector<Vec3> points;
  double error_bound;  // radians, certified
  std::uint32_t d;
};

Found search_base(std::size_t n, unsigned bits, std::uint64_t seed, unsigned steps) {
  CoveringOptions o;
  o.seed = seed;
  o.restarts = 2;
  o.hops = 2;
  o.iterations = 800;
  auto pts = optimize_covering(n, o).points;
  const auto d = dense_frequency_for_bits(2 * n - 4, bits);
  if (!d) throw usage_error(std::to_string(n) + " points do not fit " + std::to_string(bits) + " bits");
  auto score = [&](const std::vector<Vec3>& p) {
    try {
      const Certificate c = certify_barycentric(hull_polyhedron("search", p), *d);
      return c.convex ? c.error_bound : 10.0;
    } catch (const std::exception&) {
      return 10.0;
    }
  };
  double best = score(pts);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  double sigma = 0.02;
  for (unsigned s = 0; s < steps; ++s) {
    auto trial = pts;
    const std::size_t i = pick(rng);
    trial[i] = normalized(trial[i] + sigma * Vec3{g(rng), g(rng), g(rng)});
    const double e = score(trial);
    if (e < best) best = e, pts.swap(trial);
    if (s % 200 == 199) sigma *= 0.7;
  }
  return {pts, best, *d};
}

// ---- plot -----------------------------------------------------------------------

struct Series {
  std::vector<std::pair<unsigned, double>> points;  // (bits, error bound / floor)
  unsigned char rgb[3];
};

void write_png(const std::string& path, const std::vector<Series>& series, unsigned from, unsigned to) {
  const int W = 900, H = 560, L = 60, R = 20, T = 20, B = 40;
  double ymax = 1.0;
  for (const auto& s : series)
    for (const auto& p : s.points) ymax = std::max(ymax, p.second);
  ymax = std::min(ymax, 3.0);
  const double ymin = 0.95;
  std::vector<unsigned char> img(static_cast<std::size_t>(W) * H * 3, 255);
  auto put = [&](int x, int y, const unsigned char* c) {
    if (x < 0 || y < 0 || x >= W || y >= H) return;
    std::copy(c, c + 3, &img[(static_cast<std::size_t>(y) * W + x) * 3]);
  };
  auto X = [&](double b) { return L + (b - from) / std::max(1u, to - from) * (W - L - R); };
  auto Y = [&](double r) { return H - B - (std::min(r, ymax) - ymin) / (ymax - ymin) * (H - T - B); };
  const unsigned char grey[3] = {210, 210, 210}, black[3] = {0, 0, 0};
  for (unsigned b = from; b <= to; ++b)
    for (int y = T; y <= H - B; ++y) put(static_cast<int>(X(b)), y, b % 4 == 0 ? black : grey);
  for (double r = 1.0; r <= ymax + 1e-9; r += 0.05)  // a line every 5% above the floor
    for (int x = L; x <= W - R; ++x) put(x, static_cast<int>(Y(r)), std::abs(r - std::round(r)) < 1e-9 ? black : grey);
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const double x0 = X(s.points[i].first), y0 = Y(s.points[i].second);
      for (int dx = -3; dx <= 3; ++dx)
        for (int dy = -3; dy <= 3; ++dy) put(static_cast<int>(x0) + dx, static_cast<int>(y0) + dy, s.rgb);
      if (i + 1 < s.points.size()) {
        const double x1 = X(s.points[i + 1].first), y1 = Y(s.points[i + 1].second);
        for (int k = 0; k <= 400; ++k) {
          const double t = k / 400.0;
          put(static_cast<int>(x0 + t * (x1 - x0)), static_cast<int>(y0 + t * (y1 - y0)), s.rgb);
          put(static_cast<int>(x0 + t * (x1 - x0)), static_cast<int>(y0 + t * (y1 - y0)) + 1, s.rgb);
        }
      }
    }
  // Encoded in memory, then written as every output is (write_file_atomic).
  // On the heap: an automatic object changed between setjmp and longjmp
  // would be indeterminate on the error path.
  const auto encoded = std::make_unique<std::vector<unsigned char>>();
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw output_error("libpng failed writing " + path);
  }
  png_set_write_fn(
      png, encoded.get(),
      [](png_structp p, png_bytep bytes, png_size_t n) {
        auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(p));
        out->insert(out->end(), bytes, bytes + n);
      },
      nullptr);
  png_set_IHDR(png, info, W, H, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < H; ++y) png_write_row(png, &img[static_cast<std::size_t>(y) * W * 3]);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  write_file_atomic(path, encoded->data(), encoded->size());
}

}  // namespace

void setup_frontier(CLI::App* cmd) {
  static unsigned from = kFrontierMinBits, to = kFrontierMaxBits, full_to = 20, keep = 3, reference_to = 20;
  static bool json = false, redo = false;
  static std::string png_path, write, save;
  static std::vector<std::size_t> search;
  static std::vector<std::string> also;
  static unsigned search_bits = 16, steps = 1500;
  static std::uint64_t seed = 1;
  cmd->add_option("--from", from, "First budget (bits)")->capture_default_str();
  cmd->add_option("--to", to, "Last budget (bits)")->capture_default_str();
  cmd->add_flag("--json", json, "JSON output");
  cmd->add_option("--png", png_path,
                  "Also plot bound / floor against bits, lines only (no text): black floor (1.0), blue normpack "
                  "table-free, green normpack table, red fibonacci, orange octahedral-precise, purple octahedral; a "
                  "grey line every 5% above the floor. The readable plot, with axes, a legend and every comparison "
                  "line to 32 bits: python3 -m normpack.plots frontier -o FILE");
  cmd->add_flag("--recompute", redo, "Re-certify every candidate instead of reading the compiled table (slow: "
                                     "minutes, most of it at 30 to 32 bits)");
  cmd->add_option("--write", write, "With --recompute: the folder to write frontier_table.inc and "
                                    "frontier_reference.inc into (e.g. src/codecs); default: print the rows");
  cmd->add_option("--full-to", full_to, "With --recompute: try every base up to this budget")->capture_default_str();
  cmd->add_option("--keep", keep, "With --recompute: above --full-to, the bases per method kept from the previous "
                                  "budget")->capture_default_str();
  cmd->add_option("--reference-to", reference_to, "With --recompute: certify the comparison codecs (convex hull "
                                                  "of every code) up to this budget")->capture_default_str();
  cmd->add_option("--also", also, "With --recompute: dense-barycentric bases tried at every budget above --full-to");
  cmd->add_option("--search-bases", search, "Search bases of these numbers of points for the dense lattice "
                                             "(a covering, then a hill climb on the refined bound) and print them");
  cmd->add_option("--search-bits", search_bits, "With --search-bases: the budget to optimise for")->capture_default_str();
  cmd->add_option("--steps", steps, "With --search-bases: hill-climb steps")->capture_default_str();
  cmd->add_option("--seed", seed, "With --search-bases: random seed")->capture_default_str();
  cmd->add_option("--save", save, "With --search-bases: write each base as SAVE/lattice-<n>-<bits>.txt");
  cmd->callback([] {
    if (!search.empty()) {
      for (std::size_t n : search) {
        const auto t0 = std::chrono::steady_clock::now();
        const Found f = search_base(n, search_bits, seed, steps);
        const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("n %zu  F %zu  d %u  bits %u  certified bound %.6f deg  (floor %.6f)  %.1f s\n", n, 2 * n - 4,
                    f.d, search_bits, degrees(f.error_bound), degrees(floor_rad(search_bits)), sec);
        std::fflush(stdout);
        if (save.empty()) continue;
        const std::string path = save + "/lattice-" + std::to_string(n) + "-" + std::to_string(search_bits) + ".txt";
        std::ostringstream o;
        char line[128];
        o << "# " << n << " points: a base for dense-barycentric codes at " << search_bits << " bits (d = " << f.d
          << ", " << 2 * n - 4 << " faces).\n# Made by normpack itself: `normpack frontier --search-bases " << n
          << " --search-bits " << search_bits << " --steps " << steps << " --seed " << seed
          << "`:\n# optimize_covering (covering.hpp), then a hill climb on the certified bound of the refined "
             "lattice.\n";
        std::snprintf(line, sizeof line, "# refined bound at %u bits: %.6f degrees.\n# x y z, unit vectors.\n",
                      search_bits, degrees(f.error_bound));
        o << line;
        for (const Vec3& p : f.points) {
          std::snprintf(line, sizeof line, "%.17f %.17f %.17f\n", p.x, p.y, p.z);
          o << line;
        }
        const std::string text = std::move(o).str();
        write_file_atomic(path, text.data(), text.size());
      }
      return;
    }
    if (from < kFrontierMinBits || to > kFrontierMaxBits || from > to)
      throw usage_error("--from and --to must satisfy " + std::to_string(kFrontierMinBits) + " <= from <= to <= " +
                        std::to_string(kFrontierMaxBits));
    if (redo) {
      recompute(from, to, full_to, keep, reference_to, write, also);
      return;
    }
    std::map<std::pair<unsigned, std::string>, double> ref;
    for (const auto& e : frontier_reference()) ref[{e.bits, e.method}] = e.error_bound;
    nlohmann::json rows = nlohmann::json::array();
    Series free_s{{}, {30, 80, 220}}, table_s{{}, {20, 160, 60}}, floor_s{{}, {0, 0, 0}};
    Series ref_s[3] = {{{}, {220, 40, 40}}, {{}, {240, 150, 0}}, {{}, {140, 60, 170}}};
    if (!json)
      std::printf("%4s  %-44s %10s  %-34s %10s  %10s  %10s %10s %10s\n", "bits", "best table-free (method base)", "deg",
                  "best with a table", "deg", "floor deg", "fibonacci", "oct-prec", "octahedral");
    for (unsigned b = from; b <= to; ++b) {
      const auto f = best_codec(b, true);
      const auto t = best_codec(b, false);
      const double fl = floor_rad(b);
      nlohmann::json j{{"bits", b}, {"floor_deg", degrees(fl)}};
      auto describe = [](const std::optional<CodecChoice>& c) {
        return c ? nlohmann::json{{"method", c->spec.method}, {"base", c->spec.base},
                                  {"eps_max_deg", degrees(c->error_bound)}, {"table_free", c->table_free}}
                 : nlohmann::json(nullptr);
      };
      j["table_free"] = describe(f);
      j["table"] = describe(t);
      floor_s.points.push_back({b, 1.0});
      if (f) free_s.points.push_back({b, f->error_bound / fl});
      if (t) table_s.points.push_back({b, t->error_bound / fl});
      double refv[3];
      for (int k = 0; k < 3; ++k) {
        const auto it = ref.find({b, kReferences[k]});
        refv[k] = it == ref.end() ? NAN : it->second;
        j[kReferences[k] + std::string("_deg")] = std::isnan(refv[k]) ? nlohmann::json(nullptr) : nlohmann::json(degrees(refv[k]));
        if (!std::isnan(refv[k])) ref_s[k].points.push_back({b, refv[k] / fl});
      }
      rows.push_back(j);
      if (json) continue;
      auto cell = [](const std::optional<CodecChoice>& c) {
        return c ? c->spec.method + " " + c->spec.base : std::string("-");
      };
      auto num = [](double v) {
        char s[32];
        if (std::isnan(v)) std::snprintf(s, sizeof s, "%10s", "n/a");
        else std::snprintf(s, sizeof s, "%10.6f", degrees(v));
        return std::string(s);
      };
      std::printf("%4u  %-44s %s  %-34s %s  %s  %s %s %s\n", b, cell(f).c_str(), num(f ? f->error_bound : NAN).c_str(),
                  cell(t).c_str(), num(t ? t->error_bound : NAN).c_str(), num(fl).c_str(), num(refv[0]).c_str(),
                  num(refv[1]).c_str(), num(refv[2]).c_str());
    }
    if (json) print_json(rows);
    else std::printf("(comparison codecs: convex-hull bound of every code, computed up to %u bits; n/a above)\n",
                     [] { unsigned m = 0; for (const auto& e : frontier_reference()) m = std::max(m, e.bits); return m; }());
    if (!png_path.empty()) {
      write_png(png_path, {floor_s, ref_s[2], ref_s[1], ref_s[0], table_s, free_s}, from, to);
      // This image has no text (nothing here draws glyphs); the Python package
      // draws the readable one, with every comparison line past 12 bits.
      std::fprintf(stderr,
                   "note: %s has the lines only (colours in --help; no axes, numbers or legend). The readable "
                   "plot (axes with units, legend, title, every comparison line from 8 to 32 bits): "
                   "python3 -m normpack.plots frontier -o %s (docs/bounds.md)\n",
                   png_path.c_str(), png_path.c_str());
    }
  });
}

}  // namespace normpack::cli
