// The codec interface: unit vectors to b-bit codes and back, with a
// certified worst-case angular error.
//
// Every codec is immutable after construction (apart from the tables some
// build once, on first use: docs/performance.md) and safe to use from any
// number of threads at once. Encoding and decoding allocate nothing per
// call beyond those tables.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "normpack/vec3.hpp"

namespace normpack {

// Float triples at a fixed byte stride: positions, normals and other
// attributes interleaved in one vertex buffer. `stride` is in bytes and must
// be at least 12; `data` need only be 4-byte aligned.
struct StridedFloat3 {
  const std::byte* data = nullptr;
  std::size_t stride = sizeof(Float3);
  std::size_t count = 0;
};
struct MutableStridedFloat3 {
  std::byte* data = nullptr;
  std::size_t stride = sizeof(Float3);
  std::size_t count = 0;
};

// Float triples as three separate arrays (structure of arrays).
struct SoaFloat3 {
  const float* x = nullptr;
  const float* y = nullptr;
  const float* z = nullptr;
  std::size_t count = 0;
};
struct MutableSoaFloat3 {
  float* x = nullptr;
  float* y = nullptr;
  float* z = nullptr;
  std::size_t count = 0;
};

// A direction as three signed normalized 16-bit integers: component
// round(c * 32767), as GPU vertex formats (R16G16B16_SNORM) read them.
struct Snorm16x3 {
  std::int16_t x = 0, y = 0, z = 0;
  friend constexpr bool operator==(Snorm16x3 a, Snorm16x3 b) = default;
};

constexpr std::size_t kNoIndex = std::numeric_limits<std::size_t>::max();

// What a batch encode found in its input. An invalid input (a zero-length,
// NaN or infinite vector) has no direction: its output code is 0, and it is
// counted here so that the caller decides what it means. Nothing is dropped
// or moved silently.
struct EncodeReport {
  std::size_t invalid_count = 0;
  std::size_t first_invalid = kNoIndex;  // index of the first invalid input
  bool ok() const { return invalid_count == 0; }
};

// What a batch decode found: codes this codec cannot produce (see
// Codec::is_valid) decode to (0, 0, 0) and are counted here.
struct DecodeReport {
  std::size_t invalid_count = 0;
  std::size_t first_invalid = kNoIndex;
  bool ok() const { return invalid_count == 0; }
};

// The allowance, in radians, between a certified geometric bound and what a
// float32 round trip can measure when the decoded direction is rounded to
// float (each component to within 2^-24 relative, so the vector moves by at
// most 2^-24 of its length), and the double-precision arithmetic of the
// encoder (normalisation, face and vertex choice) adds at most 1e-12. A codec
// that decodes in float arithmetic says what it adds in float_allowance().
// See docs/bounds.md for the derivation.
constexpr double kFloatAllowance = 5.9604644775390625e-08 /* 2^-24 */ + 1e-12;

// The further allowance of a decode into Snorm16x3: each component of the
// decoded float direction is rounded to a multiple of 1/32767, which moves
// the vector by at most e = sqrt(3) / (2 * 32767) = 2.6430e-5 of unit length,
// and its direction by at most asin(e) < 2.6432e-5 rad (0.0015 degrees). So a
// snorm16 round trip errs by at most error_bound() + float_allowance() +
// kSnorm16Allowance.
constexpr double kSnorm16Allowance = 2.6432e-5;

// ---- threads ------------------------------------------------------------------
// Large batch calls (tens of thousands of items and more) are split into
// chunks encoded or decoded on several threads (TBB). Each item's output
// depends on that item alone, so the results, and the reports, are identical
// to one thread's. set_batch_threads(1) keeps every batch on the calling
// thread; 0 (the default) uses every core; n uses at most n threads.
// Thread-safe; applies to calls that start after it.
void set_batch_threads(unsigned threads);
unsigned batch_threads();  // as last set (0: every core)

class CodecCore;

// A codec: made by make_codec (or a factory of normpack/research/), never
// derived from outside the library (its constructor is private to the
// library's implementation tier). Per-method memory use and build costs
// (caches and nearest-point grids made on first use): docs/performance.md.
class Codec {
 public:
  virtual ~Codec() = default;
  Codec(const Codec&) = delete;
  Codec& operator=(const Codec&) = delete;

  // Identity: method name (e.g. "barycentric"), base polyhedron name (empty
  // for methods without one), and both together with the bits
  // ("barycentric:covering-34:24").
  const std::string& method() const { return method_; }
  const std::string& base() const { return base_; }
  std::string name() const;

  // Codes are integers below 2^bits().
  unsigned bits() const { return bits_; }

  // Number of distinct directions the encoder can produce.
  std::uint64_t unique_normals() const { return unique_; }

  // The certified maximum angle (radians) between a unit input and the exact
  // direction of its code (the paper's eps_max; how each method certifies
  // it: docs/bounds.md). A float32 round trip adds at most
  // float_allowance(). May take O(codes) time on the first call for large
  // budgets; cached after that; thread-safe.
  virtual double error_bound() const = 0;

  // True when encode() returns the code nearest to its input (up to double
  // rounding); which methods do, and why: docs/methods.md. O(1).
  virtual bool encodes_nearest() const = 0;

  // True when error_bound() bounds this codec's own encoder. False for a
  // method that keeps a published encoder which is not nearest: its
  // error_bound() is then the Theorem 1 bound of its code set (what a nearest
  // encoder would reach), and its own encoder may exceed it (`normpack
  // table3` measures by how much; docs/methods.md lists the methods). O(1).
  virtual bool bound_covers_encoder() const = 0;

  // The most a float32 round trip can add to error_bound(), in radians: the
  // angle between decode(code) and direction(code), plus the encoder's double
  // rounding: kFloatAllowance for codecs whose decode rounds direction(code)
  // to float, more for those that compute their float directions in float
  // arithmetic (docs/bounds.md derives each). So every float round trip errs
  // by at most error_bound() + float_allowance(). Constant; O(1).
  virtual double float_allowance() const = 0;

  // Whether `code` is one this codec can decode.
  virtual bool is_valid(std::uint32_t code) const = 0;

  // ---- one vector ---------------------------------------------------------
  // Any finite non-zero vector is normalised first (in double precision, so
  // denormal and huge inputs keep their direction). Zero, NaN and infinite
  // vectors have no direction: nullopt.
  std::optional<std::uint32_t> encode(Vec3 n) const;
  std::optional<std::uint32_t> encode(Float3 n) const { return encode(to_vec3(n)); }

  // The direction of a valid code as float32 (nullopt for an invalid code):
  // within float_allowance() - 1e-12 of direction(code), and the same bits
  // as the batch decodes give.
  std::optional<Float3> decode(std::uint32_t code) const;

  // The exact (double) unit direction of a valid code; precondition
  // is_valid(code).
  virtual Vec3 direction(std::uint32_t code) const = 0;

  // ---- batches: out.size() must equal in.size() (else std::invalid_argument)
  // Each item's code, or float direction, is the one-vector call's, bit for
  // bit, whatever the batch size, layout or thread count. O(n); some codecs
  // build a table once, on their first large batch.
  EncodeReport encode(std::span<const Float3> in, std::span<std::uint32_t> out) const;
  EncodeReport encode(StridedFloat3 in, std::span<std::uint32_t> out) const;
  DecodeReport decode(std::span<const std::uint32_t> in, std::span<Float3> out) const;
  DecodeReport decode(std::span<const std::uint32_t> in, MutableStridedFloat3 out) const;
  // Structure of arrays; and decoding into snorm16 triples (see
  // kSnorm16Allowance). Same results as the float3 calls, item by item.
  EncodeReport encode(SoaFloat3 in, std::span<std::uint32_t> out) const;
  DecodeReport decode(std::span<const std::uint32_t> in, MutableSoaFloat3 out) const;
  DecodeReport decode(std::span<const std::uint32_t> in, std::span<Snorm16x3> out) const;
  // 16-bit codes as they are stored (the codes of codecs of 16 bits or
  // fewer), widened or narrowed a block at a time inside the batch: the same
  // results as the uint32 calls on the same values, without a uint32 copy.
  // Encoding into uint16 throws std::invalid_argument for a codec of more
  // than 16 bits.
  DecodeReport decode(std::span<const std::uint16_t> in, std::span<Float3> out) const;
  DecodeReport decode(std::span<const std::uint16_t> in, MutableStridedFloat3 out) const;
  EncodeReport encode(std::span<const Float3> in, std::span<std::uint16_t> out) const;
  EncodeReport encode(StridedFloat3 in, std::span<std::uint16_t> out) const;

 private:
  friend class CodecCore;
  Codec(std::string method, std::string base, unsigned bits, std::uint64_t unique);

  std::string method_, base_;
  unsigned bits_;
  std::uint64_t unique_;
};

// Normalises v in double precision; nullopt for zero, NaN or infinite.
std::optional<Vec3> unit_direction(Vec3 v);

// ---- construction -----------------------------------------------------------

struct CodecSpec {
  std::string method;  // see codec_methods()
  std::string base;    // base polyhedron name, for methods that take one
  unsigned bits = 16;

  // "method:base:bits", or "method:bits" without a base: Codec::name() of
  // the codec make_codec builds from it.
  std::string name() const;
};

struct MethodInfo {
  std::string name;
  bool takes_base = false;
  std::string summary;
};

// Every method make_codec knows, in a fixed order. O(1); thread-safe.
const std::vector<MethodInfo>& codec_methods();

// Builds a codec. Throws std::invalid_argument with a message naming what is
// wrong (unknown method or base, bits out of range for that method and base).
// Thread-safe. Cost: table-free codecs (barycentric, dense-barycentric,
// octahedral) build in microseconds to milliseconds; table codecs build their
// table of 2^bits directions, O(2^bits) time and 12 to 24 bytes a code (the
// 24-bit subdivision codec: seconds and 190 MB; docs/performance.md, "Memory
// and first-use costs").
std::unique_ptr<Codec> make_codec(const CodecSpec& spec);

}  // namespace normpack
