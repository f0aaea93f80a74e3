// normpack table3: the paper's Table 3 (other methods at 16 bits) recomputed
// beside its figures, plus today's table-free codecs, and for each the
// measured worst error of the method's own encoder.
//
// For each method at B bits: every code decoded, duplicates merged (unique),
// the Qhull hull of the directions and Theorem 1 (hull eps_max: the bound of
// a nearest-point quantizer onto those codes, the paper's figure), and the
// worst error of the method's encoder over N random unit normals plus the
// adversarial set of encoder_error.hpp.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include <CLI/CLI.hpp>

#include "json_output.hpp"
#include "normpack/codec.hpp"
#include "normpack/research/encoder_error.hpp"
#include "normpack/research/hull_certificate.hpp"

namespace normpack::cli {
namespace {

struct Row {
  const char* label;
  CodecSpec spec;
  std::optional<std::uint64_t> paper_unique;  // Table 3, 16 bits
  std::optional<double> paper_eps_deg;
};

// Griffith, Koutek and Post 2007, Table 3, as printed (../shared/paper/TABLES.md),
// then the table-free codecs the paper predates.
const std::vector<Row>& rows() {
  static const std::vector<Row> r{
      {"subdivision, covering 1 (17)", {"subdivision", "covering-17", 16}, 61442, 0.561},
      {"BIFS (MPEG-4 scenes; QSplat)", {"bifs", "", 16}, 64896, 0.612},
      {"HEALPix", {"healpix", "", 16}, 49154, 0.682},
      {"Cube (Ahn et al.)", {"cube", "", 16}, 64896, 0.779},
      {"Spherical coordinates", {"spherical", "", 16}, 65026, 0.787},
      {"Deering", {"deering", "", 16}, 24578, 1.26},
      {"Octahedron (Botsch et al.)", {"octahedron", "", 16}, 32768, 1.26},
      {"3DMC (Taubin et al.)", {"3dmc", "", 16}, 32258, 1.27},
      {"PNORMS (icosahedron)", {"pnorms", "icosahedron", 16}, 27200, 1.36},
      {"Projection (Isenburg, Snoeyink)", {"projection", "", 16}, 41712, 1.38},
      {"octahedral (meshoptimizer)", {"octahedral", "", 16}, std::nullopt, std::nullopt},
      {"octahedral-precise (Cigolle)", {"octahedral-precise", "", 16}, std::nullopt, std::nullopt},
      {"fibonacci (Keinert et al.)", {"fibonacci", "", 16}, std::nullopt, std::nullopt},
  };
  return r;
}

std::string opt_text(const std::optional<std::uint64_t>& v) { return v ? std::to_string(*v) : "-"; }

}  // namespace

void setup_table3(CLI::App* cmd) {
  static unsigned bits = 16;
  static std::uint64_t samples = 10'000'000;
  static bool json = false;
  cmd->add_option("--bits", bits, "Bits per code (the paper's figures are for 16; hull up to 24)")
      ->capture_default_str()
      ->check(CLI::Range(1u, kMaxHullBits));
  cmd->add_option("--samples", samples, "Random unit normals per method for the measured error")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 40));
  cmd->add_flag("--json", json, "One JSON object per method");
  cmd->callback([] {
    nlohmann::json out = nlohmann::json::array();
    const bool paper = bits == 16;
    if (!json) {
      std::printf("Griffith et al. 2007, Table 3 at %u bits: unique normals, the Theorem 1 bound of the hull of all\n"
                  "decoded codes (nearest-point quantization), and the worst error measured for the method's own\n"
                  "encoder over %llu random unit normals plus adversarial ones. Degrees.\n\n",
                  bits, static_cast<unsigned long long>(samples));
      std::printf("%-32s %9s %9s %11s | %9s %9s\n", "method", "unique", "hull eps", "encoder max", "paper N",
                  "paper eps");
    }
    for (const Row& row : rows()) {
      CodecSpec spec = row.spec;
      spec.bits = bits;
      std::unique_ptr<Codec> codec;
      try {
        codec = make_codec(spec);
      } catch (const std::invalid_argument& e) {
        if (!json) std::printf("%-32s (%s)\n", row.label, e.what());
        continue;
      }
      const HullCertificate h = certify_codec(*codec);
      const EncoderError e = measure_encoder_error(*codec, samples);
      const double hull_deg = degrees(h.error_bound), enc_deg = degrees(e.max());
      if (json) {
        out.push_back({{"method", codec->method()},
                       {"base", codec->base()},
                       {"bits", bits},
                       {"unique", h.unique},
                       {"hull_eps_max_deg", hull_deg},
                       {"origin_inside", h.origin_inside},
                       {"encoder_max_deg", enc_deg},
                       {"encoder_samples", e.random_inputs + e.adversarial_inputs},
                       {"paper_unique", paper && row.paper_unique ? nlohmann::json(*row.paper_unique) : nlohmann::json()},
                       {"paper_eps_max_deg",
                        paper && row.paper_eps_deg ? nlohmann::json(*row.paper_eps_deg) : nlohmann::json()}});
        continue;
      }
      char paper_eps[16] = "-";
      if (paper && row.paper_eps_deg) std::snprintf(paper_eps, sizeof paper_eps, "%.3g", *row.paper_eps_deg);
      std::printf("%-32s %9llu %9.4f%s %11.4f | %9s %9s\n", row.label, static_cast<unsigned long long>(h.unique),
                  hull_deg, h.origin_inside ? " " : "!", enc_deg,
                  paper ? opt_text(row.paper_unique).c_str() : "-", paper_eps);
    }
    if (json) print_json(out);
    else
      std::printf("\n'!' marks a hull that does not contain the origin (its bound is meaningless). The hull bound\n"
                  "assumes nearest-point quantization; 'encoder max' is what the method's own encoder reached.\n"
                  "See docs/methods.md for each method's layout and what differs from the paper.\n");
  });
}

}  // namespace normpack::cli
