// The codec base: input policy, batch loops, float conversion.
#include "core/codec_core.hpp"
#include "core/parallel_batch.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace normpack {

Codec::Codec(std::string method, std::string base, unsigned bits, std::uint64_t unique)
    : method_(std::move(method)), base_(std::move(base)), bits_(bits), unique_(unique) {}

std::string CodecSpec::name() const {
  return method + ":" + (base.empty() ? "" : base + ":") + std::to_string(bits);
}

std::string Codec::name() const { return CodecSpec{method_, base_, bits_}.name(); }

std::optional<Vec3> unit_direction(Vec3 v) {
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return std::nullopt;
  // Scale by the largest component first: squaring a denormal underflows,
  // squaring 1e200 overflows, and either would lose the direction.
  const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (m == 0) return std::nullopt;
  const Vec3 s = (1.0 / m) * v;
  return normalized(s);
}

std::optional<std::uint32_t> Codec::encode(Vec3 n) const {
  const auto u = unit_direction(n);
  if (!u) return std::nullopt;
  return core(*this).encode_unit(*u);
}

std::optional<Float3> Codec::decode(std::uint32_t code) const {
  if (!is_valid(code)) return std::nullopt;
  return core(*this).decode_valid(code);
}

namespace {

inline Float3 load_float3(const std::byte* p) {
  Float3 f;
  std::memcpy(&f, p, sizeof f);
  return f;
}

inline void store_float3(std::byte* p, Float3 f) { std::memcpy(p, &f, sizeof f); }

void check_sizes(std::size_t in, std::size_t out, std::size_t stride) {
  if (in != out)
    throw std::invalid_argument("batch sizes differ: " + std::to_string(in) + " inputs, " +
                                std::to_string(out) + " outputs");
  if (stride < sizeof(Float3))
    throw std::invalid_argument("stride " + std::to_string(stride) + " is less than 12 bytes");
}

}  // namespace

void CodecCore::encode_strided(const std::byte* in, std::size_t stride, std::size_t count,
                           std::uint32_t* out, EncodeReport& report) const {
  for (std::size_t i = 0; i < count; ++i) {
    const auto u = unit_direction(to_vec3(load_float3(in + i * stride)));
    if (!u) {
      if (report.invalid_count++ == 0) report.first_invalid = i;
      out[i] = 0;
      continue;
    }
    out[i] = encode_unit(*u);
  }
}

void CodecCore::decode_strided(const std::uint32_t* in, std::size_t count, std::byte* out,
                           std::size_t stride, DecodeReport& report, bool /*streaming*/) const {
  for (std::size_t i = 0; i < count; ++i) {
    Float3 f{};
    if (is_valid(in[i])) {
      f = decode_valid(in[i]);
    } else if (report.invalid_count++ == 0) {
      report.first_invalid = i;
    }
    store_float3(out + i * stride, f);
  }
}

namespace {

std::atomic<unsigned> g_batch_threads{0};

}  // namespace

void set_batch_threads(unsigned threads) { g_batch_threads.store(threads, std::memory_order_relaxed); }
unsigned batch_threads() { return g_batch_threads.load(std::memory_order_relaxed); }

EncodeReport Codec::encode(std::span<const Float3> in, std::span<std::uint32_t> out) const {
  return encode(StridedFloat3{reinterpret_cast<const std::byte*>(in.data()), sizeof(Float3), in.size()}, out);
}

EncodeReport Codec::encode(StridedFloat3 in, std::span<std::uint32_t> out) const {
  check_sizes(in.count, out.size(), in.stride);
  return run_batch<EncodeReport>(in.count, [&](std::size_t b, std::size_t e, EncodeReport& r) {
    core(*this).encode_strided(in.data + b * in.stride, in.stride, e - b, out.data() + b, r);
  });
}

DecodeReport Codec::decode(std::span<const std::uint32_t> in, std::span<Float3> out) const {
  return decode(in, MutableStridedFloat3{reinterpret_cast<std::byte*>(out.data()), sizeof(Float3), out.size()});
}

DecodeReport Codec::decode(std::span<const std::uint32_t> in, MutableStridedFloat3 out) const {
  check_sizes(in.size(), out.count, out.stride);
  const bool streaming = in.size() * out.stride >= kStreamingDecodeBytes;
  return run_batch<DecodeReport>(in.size(), [&](std::size_t b, std::size_t e, DecodeReport& r) {
    core(*this).decode_strided(in.data() + b, e - b, out.data + b * out.stride, out.stride, r, streaming);
  });
}

namespace {
constexpr std::size_t kLocalBlock = 1024;
// uint16 codes are widened into blocks of this many on the stack: large
// enough that a kernel call's fixed cost is lost in its work (a 16-bit decode
// runs at a few codes a nanosecond), small enough to stay in L1 and L2.
constexpr std::size_t kWideBlock = 8192;

// In runs of 16, a trip count the compiler vectorizes at -O2 (a loop of
// unknown count it leaves scalar, which cost a fifth of a 16-bit decode).
void widen(const std::uint16_t* in, std::size_t n, std::uint32_t* out) {
  std::size_t i = 0;
  for (; i + 16 <= n; i += 16)
    for (std::size_t k = 0; k < 16; ++k) out[i + k] = in[i + k];
  for (; i < n; ++i) out[i] = in[i];
}
}  // namespace

namespace {
void narrow(const std::uint32_t* in, std::size_t n, std::uint16_t* out) {
  std::size_t i = 0;
  for (; i + 16 <= n; i += 16)
    for (std::size_t k = 0; k < 16; ++k) out[i + k] = static_cast<std::uint16_t>(in[i + k]);
  for (; i < n; ++i) out[i] = static_cast<std::uint16_t>(in[i]);
}
}  // namespace

EncodeReport Codec::encode(std::span<const Float3> in, std::span<std::uint16_t> out) const {
  return encode(StridedFloat3{reinterpret_cast<const std::byte*>(in.data()), sizeof(Float3), in.size()}, out);
}

EncodeReport Codec::encode(StridedFloat3 in, std::span<std::uint16_t> out) const {
  if (bits() > 16)
    throw std::invalid_argument(name() + ": uint16 codes hold 16 bits, this codec's take " + std::to_string(bits()));
  check_sizes(in.count, out.size(), in.stride);
  return run_batch<EncodeReport>(in.count, [&](std::size_t b, std::size_t e, EncodeReport& r) {
    std::uint32_t block[kWideBlock];
    for (std::size_t s = b; s < e; s += kWideBlock) {
      const std::size_t n = std::min(kWideBlock, e - s);
      EncodeReport local;
      core(*this).encode_strided(in.data + s * in.stride, in.stride, n, block, local);
      narrow(block, n, out.data() + s);
      if (local.invalid_count && r.invalid_count == 0) r.first_invalid = s - b + local.first_invalid;
      r.invalid_count += local.invalid_count;
    }
  });
}

DecodeReport Codec::decode(std::span<const std::uint16_t> in, std::span<Float3> out) const {
  return decode(in, MutableStridedFloat3{reinterpret_cast<std::byte*>(out.data()), sizeof(Float3), out.size()});
}

DecodeReport Codec::decode(std::span<const std::uint16_t> in, MutableStridedFloat3 out) const {
  check_sizes(in.size(), out.count, out.stride);
  const bool streaming = in.size() * out.stride >= kStreamingDecodeBytes;
  return run_batch<DecodeReport>(in.size(), [&](std::size_t b, std::size_t e, DecodeReport& r) {
    std::uint32_t block[kWideBlock];
    for (std::size_t s = b; s < e; s += kWideBlock) {
      const std::size_t n = std::min(kWideBlock, e - s);
      widen(in.data() + s, n, block);
      DecodeReport local;
      core(*this).decode_strided(block, n, out.data + s * out.stride, out.stride, local, streaming);
      if (local.invalid_count && r.invalid_count == 0) r.first_invalid = s - b + local.first_invalid;
      r.invalid_count += local.invalid_count;
    }
  });
}

EncodeReport Codec::encode(SoaFloat3 in, std::span<std::uint32_t> out) const {
  check_sizes(in.count, out.size(), sizeof(Float3));
  return run_batch<EncodeReport>(in.count, [&](std::size_t b, std::size_t e, EncodeReport& r) {
    Float3 block[kLocalBlock];
    for (std::size_t s = b; s < e; s += kLocalBlock) {
      const std::size_t n = std::min(kLocalBlock, e - s);
      for (std::size_t i = 0; i < n; ++i) block[i] = {in.x[s + i], in.y[s + i], in.z[s + i]};
      EncodeReport local;
      core(*this).encode_strided(reinterpret_cast<const std::byte*>(block), sizeof(Float3), n, out.data() + s, local);
      if (local.invalid_count && r.invalid_count == 0) r.first_invalid = s - b + local.first_invalid;
      r.invalid_count += local.invalid_count;
    }
  });
}

namespace {

// Decodes `count` codes in float3 blocks on the stack and hands each block
// to store(first index, block, n): the layouts decode_strided cannot write.
template <class DecodeBlock, class Store>
DecodeReport decode_through_blocks(std::size_t count, DecodeBlock decode_block, Store store) {
  return run_batch<DecodeReport>(count, [&](std::size_t b, std::size_t e, DecodeReport& r) {
    Float3 block[kLocalBlock];
    for (std::size_t s = b; s < e; s += kLocalBlock) {
      const std::size_t n = std::min(kLocalBlock, e - s);
      DecodeReport local;
      decode_block(s, n, block, local);
      store(s, block, n);
      if (local.invalid_count && r.invalid_count == 0) r.first_invalid = s - b + local.first_invalid;
      r.invalid_count += local.invalid_count;
    }
  });
}

}  // namespace

DecodeReport Codec::decode(std::span<const std::uint32_t> in, MutableSoaFloat3 out) const {
  check_sizes(in.size(), out.count, sizeof(Float3));
  return decode_through_blocks(
      in.size(),
      [&](std::size_t s, std::size_t n, Float3* block, DecodeReport& r) {
        core(*this).decode_strided(in.data() + s, n, reinterpret_cast<std::byte*>(block), sizeof(Float3), r, false);
      },
      [&](std::size_t s, const Float3* block, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) out.x[s + i] = block[i].x, out.y[s + i] = block[i].y, out.z[s + i] = block[i].z;
      });
}

DecodeReport Codec::decode(std::span<const std::uint32_t> in, std::span<Snorm16x3> out) const {
  check_sizes(in.size(), out.size(), sizeof(Float3));
  const auto q = [](float c) { return static_cast<std::int16_t>(std::lrint(static_cast<double>(c) * 32767.0)); };
  return decode_through_blocks(
      in.size(),
      [&](std::size_t s, std::size_t n, Float3* block, DecodeReport& r) {
        core(*this).decode_strided(in.data() + s, n, reinterpret_cast<std::byte*>(block), sizeof(Float3), r, false);
      },
      [&](std::size_t s, const Float3* block, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) out[s + i] = {q(block[i].x), q(block[i].y), q(block[i].z)};
      });
}

}  // namespace normpack
