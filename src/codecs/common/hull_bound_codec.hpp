// A base for the comparison methods (the paper's Table 3 and today's
// table-free codecs): their error_bound() is the Theorem 1 bound of their
// code set (include/normpack/research/hull_certificate.hpp), computed on first use.
//
// That is the figure the paper's Table 3 prints and it assumes nearest-point
// quantization; these methods' own encoders are not nearest-point
// (encodes_nearest() is false), so an input can land further from its code
// than this figure: `normpack table3` measures by how much. Above
// kMaxHullBits the hull does not fit in memory and error_bound() throws
// std::domain_error.
//
// Batch decode: up to kMaxTableBits, the first batch of kTableBatch codes or
// more builds a table of every code's decode_valid() (under 1 MB,
// milliseconds; NaN for codes that are not valid), and batches then run the
// lookup kernel of the table-index codecs (kernels/lookup_decode.hpp): the same floats,
// at the speed of one lookup instead of each method's trigonometry. Codes
// whose entry is NaN go to the scalar path, which reports them.
#pragma once

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>

#include "kernels/lookup_decode.hpp"
#include "core/codec_core.hpp"
#include "normpack/research/hull_certificate.hpp"
#include "util/once_isolated.hpp"

namespace normpack {

class HullBoundCodec : public CodecCore {
 public:
  double error_bound() const override {
    if (bits() > kMaxHullBits)
      throw std::domain_error(name() + ": the code-set bound is computed up to " + std::to_string(kMaxHullBits) +
                              " bits");
    call_once_isolated(once_, [&] { error_bound_ = certify_codec(*this).error_bound; });
    return error_bound_;
  }
  bool encodes_nearest() const override { return false; }
  bool bound_covers_encoder() const override { return false; }

  static constexpr unsigned kMaxTableBits = 16;
  static constexpr std::size_t kTableBatch = 1024;

 protected:
  using CodecCore::CodecCore;

  void decode_strided(const std::uint32_t* in, std::size_t count, std::byte* out, std::size_t stride,
                      DecodeReport& report, bool streaming) const override {
    if (count < kTableBatch || bits() > kMaxTableBits) return CodecCore::decode_strided(in, count, out, stride, report, streaming);
    call_once_isolated(table_once_, [&] { build_table(); });
    const auto size = static_cast<std::uint32_t>(table_.size() / 3);
    simd::decode_blocks(*this, in, count, out, stride, report, streaming,
                        [&](const std::uint32_t* codes, std::size_t n, float* xyz, std::uint32_t* deferred, bool stream) {
                          std::size_t k = simd::lookup_decode(table_.data(), size, codes, n, xyz, deferred, stream);
                          if (!holes_) return k;
                          // The invalid codes inside the table, in index order with the
                          // kernel's own, as decode_blocks reports them. The kernel's are
                          // the codes past the table and, on AVX-512 and in AVX2's
                          // streaming loop, every lane of a vector holding one, which
                          // can hold a hole too: listing that lane twice counted it
                          // twice as invalid (tests/kernels/test_simd_targets.cpp, Streaming).
                          const std::size_t past = k;
                          for (std::size_t i = 0, s = 0; i < n; ++i)
                            if (codes[i] < size && std::isnan(table_[3 * std::size_t{codes[i]}])) {
                              while (s < past && deferred[s] < i) ++s;
                              if (s == past || deferred[s] != i) deferred[k++] = static_cast<std::uint32_t>(i);
                            }
                          if (past != 0 && k != past) std::inplace_merge(deferred, deferred + past, deferred + k);
                          return k;
                        });
  }

 private:
  // Up to the last valid code (the kernel defers every code past the table
  // itself, so only invalid codes before it need the scan).
  void build_table() const {
    std::uint32_t end = std::uint32_t{1} << bits();
    while (end > 0 && !is_valid(end - 1)) --end;
    table_ = simd::lookup_table(end, [&](std::size_t c) {
      const auto code = static_cast<std::uint32_t>(c);
      if (is_valid(code)) return decode_valid(code);
      holes_ = true;
      return Float3{NAN, NAN, NAN};
    });
  }

  mutable std::once_flag once_;
  mutable double error_bound_ = 0;
  mutable std::once_flag table_once_;
  mutable HugePageVector<float> table_;  // every code's float direction, NaN where invalid
  mutable bool holes_ = false;           // whether any entry is NaN
};

// "<method> takes <lo> to <hi> bits, not <bits>"
inline std::invalid_argument bits_range_error(const std::string& method, unsigned lo, unsigned hi, unsigned bits) {
  return std::invalid_argument(method + " takes " + std::to_string(lo) + " to " + std::to_string(hi) +
                               " bits, not " + std::to_string(bits));
}

}  // namespace normpack
