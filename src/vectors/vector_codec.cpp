// The vector codec: a direction code and a magnitude code in one integer.
#include "normpack/vector_codec.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/parallel_batch.hpp"
#include "vectors/magnitude_quantizer.hpp"

namespace normpack {
namespace {

std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

constexpr std::size_t kBlock = 2048;

}  // namespace

std::string VectorCodecSpec::name() const {
  return std::string(scale == MagnitudeScale::logarithmic ? "log(" : "linear(") + shortest(min_magnitude) + "," +
         shortest(max_magnitude) + "):" + std::to_string(magnitude_bits) + "+" + direction.name();
}

VectorCodec::~VectorCodec() = default;

VectorCodec::VectorCodec(const VectorCodecSpec& spec) : spec_(spec) {
  direction_ = make_codec(spec.direction);
  if (!direction_->bound_covers_encoder())
    throw std::invalid_argument(direction_->name() +
                                " keeps a published encoder that its bound does not cover: no certified vector "
                                "bound can rest on it (docs/methods.md lists the methods)");
  auto q = std::make_unique<vectors::MagnitudeQuantizer>(vectors::make_magnitude_quantizer(
      spec.scale, spec.magnitude_bits, spec.min_magnitude, spec.max_magnitude, spec.magnitude_step));
  spec_.magnitude_step = q->step;
  bounds_ = vectors::vector_bounds(direction_->error_bound() + direction_->float_allowance(), *q);
  quantizer_ = std::move(q);
}

double VectorCodec::bin_edge(std::uint32_t i) const { return quantizer_->edges.at(i); }
float VectorCodec::bin_value(std::uint32_t c) const { return quantizer_->values.at(c - 1); }

std::optional<std::uint64_t> VectorCodec::encode(Float3 v) const {
  const double m = vector_magnitude(v);
  if (m == 0) return 0;
  if (!std::isfinite(m) || m < spec_.min_magnitude || m > spec_.max_magnitude) return std::nullopt;
  const std::optional<std::uint32_t> d = direction_->encode(v);
  if (!d) return std::nullopt;
  return std::uint64_t{*d} | (std::uint64_t{(quantizer_->bin(m) + 1)} << direction_bits());
}

bool VectorCodec::is_valid(std::uint64_t code) const {
  if (bits() < 64 && (code >> bits()) != 0) return false;
  const unsigned d = direction_bits();
  const std::uint64_t dir = code & ((std::uint64_t{1} << d) - 1);
  if ((code >> d) == 0) return dir == 0;
  return direction_->is_valid(static_cast<std::uint32_t>(dir));
}

std::optional<Float3> VectorCodec::decode(std::uint64_t code) const {
  if (!is_valid(code)) return std::nullopt;
  const unsigned d = direction_bits();
  const std::uint64_t mc = code >> d;
  if (mc == 0) return Float3{0, 0, 0};
  const Float3 u = *direction_->decode(static_cast<std::uint32_t>(code & ((std::uint64_t{1} << d) - 1)));
  const float c = quantizer_->values[mc - 1];
  return Float3{c * u.x, c * u.y, c * u.z};
}

VectorEncodeReport VectorCodec::encode(std::span<const Float3> in, std::span<std::uint64_t> out) const {
  if (in.size() != out.size())
    throw std::invalid_argument("VectorCodec::encode: " + std::to_string(in.size()) + " vectors but " +
                                std::to_string(out.size()) + " codes");
  const unsigned d = direction_bits();
  const double lo = spec_.min_magnitude, top = spec_.max_magnitude;
  const vectors::MagnitudeQuantizer& q = *quantizer_;
  const auto body = [&](std::size_t b, std::size_t e, VectorEncodeReport& r) {
    std::uint32_t dirs[kBlock];
    for (std::size_t at = b; at < e; at += kBlock) {
      const std::size_t m = std::min(kBlock, e - at);
      direction_->encode(in.subspan(at, m), std::span<std::uint32_t>(dirs, m));
      for (std::size_t i = 0; i < m; ++i) {
        const double mag = vector_magnitude(in[at + i]);
        std::uint64_t code = 0;
        if (mag == 0) {
        } else if (!std::isfinite(mag)) {
          if (r.invalid_count++ == 0) r.first_invalid = at + i - b;
        } else if (mag < lo || mag > top) {
          if (r.out_of_range_count++ == 0) r.first_out_of_range = at + i - b;
        } else {
          code = std::uint64_t{dirs[i]} | (std::uint64_t{(q.bin(mag) + 1)} << d);
        }
        out[at + i] = code;
      }
    }
  };
  const std::vector<VectorEncodeReport> parts = run_batch_chunks<VectorEncodeReport>(in.size(), body);
  VectorEncodeReport report;
  for (std::size_t c = 0; c < parts.size(); ++c) {
    const std::size_t base = batch_chunk_begin(c);
    if (parts[c].invalid_count && !report.invalid_count) report.first_invalid = base + parts[c].first_invalid;
    if (parts[c].out_of_range_count && !report.out_of_range_count)
      report.first_out_of_range = base + parts[c].first_out_of_range;
    report.invalid_count += parts[c].invalid_count;
    report.out_of_range_count += parts[c].out_of_range_count;
  }
  return report;
}

DecodeReport VectorCodec::decode(std::span<const std::uint64_t> in, std::span<Float3> out) const {
  if (in.size() != out.size())
    throw std::invalid_argument("VectorCodec::decode: " + std::to_string(in.size()) + " codes but " +
                                std::to_string(out.size()) + " vectors");
  const unsigned d = direction_bits(), total = bits();
  const std::uint64_t dir_mask = (std::uint64_t{1} << d) - 1;
  const float* values = quantizer_->values.data();
  const auto body = [&](std::size_t b, std::size_t e, DecodeReport& r) {
    std::uint32_t dirs[kBlock];
    for (std::size_t at = b; at < e; at += kBlock) {
      const std::size_t m = std::min(kBlock, e - at);
      for (std::size_t i = 0; i < m; ++i) dirs[i] = static_cast<std::uint32_t>(in[at + i] & dir_mask);
      direction_->decode(std::span<const std::uint32_t>(dirs, m), out.subspan(at, m));
      for (std::size_t i = 0; i < m; ++i) {
        const std::uint64_t code = in[at + i];
        const std::uint64_t mc = code >> d;
        Float3& v = out[at + i];
        // A valid direction is a unit vector: (0, 0, 0) marks an invalid one.
        const bool bad_direction = v.x == 0 && v.y == 0 && v.z == 0;
        if ((total < 64 && (code >> total) != 0) || (mc == 0 ? dirs[i] != 0 : bad_direction)) {
          v = {0, 0, 0};
          if (r.invalid_count++ == 0) r.first_invalid = at + i - b;
        } else if (mc == 0) {
          v = {0, 0, 0};
        } else {
          const float c = values[mc - 1];
          v = {c * v.x, c * v.y, c * v.z};
        }
      }
    }
  };
  return run_batch<DecodeReport>(in.size(), body);
}

// The squares of floats are exact, so this is within 1.5 double ulps of the
// true length, however small or large v is.
double vector_magnitude(Float3 v) {
  const double x = v.x, y = v.y, z = v.z;
  return std::sqrt(x * x + y * y + z * z);
}

std::optional<std::pair<double, double>> magnitude_range(std::span<const Float3> in) {
  double lo = INFINITY, hi = 0;
  for (const Float3& v : in) {
    const double m = vector_magnitude(v);
    if (m > 0 && std::isfinite(m)) {
      lo = std::min(lo, m);
      hi = std::max(hi, m);
    }
  }
  if (hi == 0) return std::nullopt;
  return std::pair{lo, hi};
}

}  // namespace normpack
