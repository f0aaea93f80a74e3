// normpack._normpack: the C++ half of the Python package. It turns NumPy
// arrays into the library's spans and back, releases the GIL around every
// batch, and leaves names, docstrings and error policy to normpack/__init__.py
// (the public half), so that this file only moves bytes.
//
// Layouts: the library's batch calls take float triples either contiguous or
// at a fixed byte stride, and uint32 codes contiguous. An array that fits
// (float32, last axis contiguous, leading axes that collapse into one stride)
// goes to the library as it is; anything else (float64, uint16 codes, any other
// strides) goes through chunks of 32 K items staged in small buffers, on the
// library's own thread setting, so no input is ever copied whole; uint16 codes
// into a large output go in pieces that keep the library's streaming stores.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "normpack/normpack.hpp"

namespace py = pybind11;
using namespace normpack;

namespace {

// The library's chunk size for threaded batches (src/codecs/codec.cpp): below
// kParallelBatch (64 K) a batch call stays on its calling thread, so chunks of
// this size run their library call serially inside our own parallel loop.
constexpr std::size_t kChunk = std::size_t{1} << 15;


struct Counted {
  std::size_t invalid_count = 0;
  std::size_t first_invalid = kNoIndex;
  void add(std::size_t count, std::size_t first) {
    if (count == 0) return;
    if (invalid_count == 0) first_invalid = first;
    invalid_count += count;
  }
};

// A chunk's staging buffer, left uninitialised (every item is written before
// it is read).
template <class T>
std::unique_ptr<T[]> staging(std::size_t n) {
  return std::unique_ptr<T[]>(new T[n]);
}

py::object index_or_none(std::size_t i) {
  return i == kNoIndex ? py::object(py::none()) : py::object(py::int_(i));
}

// Runs body(begin, end, counted) over [0, n) in chunks, as the library's
// run_batch does: on this thread for small batches or batch_threads() == 1,
// else on TBB with at most batch_threads() threads (0: every core). Chunks'
// counts are merged in order, so the result is one thread's.
template <class Body>
Counted run_chunks(std::size_t n, Body body) {
  Counted total;
  const unsigned threads = batch_threads();
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  if (chunks <= 1 || threads == 1) {
    for (std::size_t c = 0; c < chunks; ++c) {
      Counted part;
      const std::size_t b = c * kChunk;
      body(b, std::min(n, b + kChunk), part);
      total.add(part.invalid_count, part.first_invalid);
    }
    return total;
  }
  std::vector<Counted> parts(chunks);
  const auto run = [&] {
    tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
      const std::size_t b = c * kChunk;
      body(b, std::min(n, b + kChunk), parts[c]);
    });
  };
  if (threads == 0) {
    run();
  } else {
    tbb::task_arena arena(static_cast<int>(std::min(threads, 4096u)));
    arena.execute(run);
  }
  for (const Counted& p : parts) total.add(p.invalid_count, p.first_invalid);
  return total;
}

// The byte offset of every item of an array's leading axes (all axes but
// the last for vectors, all axes for codes), walked in C order from any flat
// index: strides of any sign or size, broadcasts included.
class ItemWalker {
 public:
  ItemWalker(const py::array& a, std::size_t leading) {
    for (std::size_t d = 0; d < leading; ++d) {
      shape_.push_back(static_cast<std::size_t>(a.shape(d)));
      strides_.push_back(a.strides(d));
    }
  }
  // The single stride of the leading axes when they collapse into one (a
  // plain or strided run of items), else nullopt.
  std::optional<py::ssize_t> single_stride() const {
    std::optional<py::ssize_t> s;
    std::size_t inner = 1;  // items in the axes after d
    py::ssize_t inner_stride = 0;
    for (std::size_t d = shape_.size(); d-- > 0;) {
      if (shape_[d] == 1) continue;
      if (!s) {
        s = strides_[d];
      } else if (strides_[d] != inner_stride * static_cast<py::ssize_t>(inner)) {
        return std::nullopt;
      }
      inner_stride = *s;
      inner *= shape_[d];
    }
    return s ? s : std::optional<py::ssize_t>(0);
  }
  // Calls f(k, byte offset) for items [begin, end).
  template <class F>
  void walk(std::size_t begin, std::size_t end, F f) const {
    const std::size_t k = shape_.size();
    std::vector<std::size_t> idx(k);
    std::size_t rest = begin;
    py::ssize_t off = 0;
    for (std::size_t d = k; d-- > 0;) {
      idx[d] = rest % shape_[d];
      rest /= shape_[d];
      off += static_cast<py::ssize_t>(idx[d]) * strides_[d];
    }
    for (std::size_t i = begin; i < end; ++i) {
      f(i, off);
      for (std::size_t d = k; d-- > 0;) {
        if (++idx[d] < shape_[d]) {
          off += strides_[d];
          break;
        }
        off -= static_cast<py::ssize_t>(shape_[d] - 1) * strides_[d];
        idx[d] = 0;
      }
    }
  }

 private:
  std::vector<std::size_t> shape_;
  std::vector<py::ssize_t> strides_;
};

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) {
    if (d) s += ", ";
    s += std::to_string(a.shape(d));
  }
  if (a.ndim() == 1) s += ",";
  return s + ")";
}

// codes.shape + (3,), as Python writes it.
std::string vector_shape_text(const py::array& codes) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < codes.ndim(); ++d) s += std::to_string(codes.shape(d)) + ", ";
  return s + "3)";
}

std::string dtype_text(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

bool is_float(const py::array& a, std::size_t size) {
  return a.dtype().kind() == 'f' && static_cast<std::size_t>(a.itemsize()) == size;
}

// Triples of float32 at a fixed stride, the form the library takes, when the
// array is one: last axis contiguous, leading axes one stride of at least 12
// bytes, 4-byte aligned.
std::optional<py::ssize_t> library_stride(const py::array& a, const ItemWalker& w, std::size_t n) {
  if (!is_float(a, 4) || a.strides(a.ndim() - 1) != 4) return std::nullopt;
  if (reinterpret_cast<std::uintptr_t>(a.data()) % 4 != 0) return std::nullopt;
  const auto s = w.single_stride();
  if (!s) return std::nullopt;
  if (n <= 1) return py::ssize_t{12};
  if (*s < 12 || *s % 4 != 0) return std::nullopt;
  return s;
}

Float3 load_float3(const std::byte* p, py::ssize_t component_stride) {
  Float3 f;
  std::memcpy(&f.x, p, 4);
  std::memcpy(&f.y, p + component_stride, 4);
  std::memcpy(&f.z, p + 2 * component_stride, 4);
  return f;
}

Vec3 load_vec3(const std::byte* p, py::ssize_t component_stride) {
  Vec3 v;
  std::memcpy(&v.x, p, 8);
  std::memcpy(&v.y, p + component_stride, 8);
  std::memcpy(&v.z, p + 2 * component_stride, 8);
  return v;
}

// Codes of any integer dtype, read as uint32; read() is false for a value
// outside [0, 2^32), which is no code of any codec (decoded as an invalid one).
struct CodeReader {
  char kind;
  std::size_t size;
  bool read(const std::byte* p, std::uint32_t& code) const {
    if (kind == 'u') {
      std::uint64_t v = 0;
      switch (size) {
        case 1: { std::uint8_t x; std::memcpy(&x, p, 1); v = x; break; }
        case 2: { std::uint16_t x; std::memcpy(&x, p, 2); v = x; break; }
        case 4: { std::uint32_t x; std::memcpy(&x, p, 4); v = x; break; }
        default: std::memcpy(&v, p, 8);
      }
      code = static_cast<std::uint32_t>(v);
      return v <= 0xffffffffu;
    }
    std::int64_t v = 0;
    switch (size) {
      case 1: { std::int8_t x; std::memcpy(&x, p, 1); v = x; break; }
      case 2: { std::int16_t x; std::memcpy(&x, p, 2); v = x; break; }
      case 4: { std::int32_t x; std::memcpy(&x, p, 4); v = x; break; }
      default: std::memcpy(&v, p, 8);
    }
    code = static_cast<std::uint32_t>(v);
    return v >= 0 && v <= 0xffffffffll;
  }
};

class PyCodec {
 public:
  explicit PyCodec(const CodecSpec& spec) : codec_(make_codec(spec)) {}
  const Codec& codec() const { return *codec_; }

  // vectors (..., 3) float32/float64 [, out: C-contiguous uint16/uint32 of
  // the leading shape] -> (codes, invalid_count, first_invalid)
  py::tuple encode(const py::array& in, const py::object& out_arg) const {
    if (in.ndim() < 1 || in.shape(in.ndim() - 1) != 3 || !(is_float(in, 4) || is_float(in, 8)))
      throw py::value_error("encode: expected an array of shape (..., 3) of float32 or float64, got shape " +
                            shape_text(in) + " of " + dtype_text(in));
    const std::size_t lead = static_cast<std::size_t>(in.ndim() - 1);
    std::vector<py::ssize_t> shape(in.shape(), in.shape() + lead);
    bool narrow = codec_->bits() <= 16;
    py::array out;
    if (out_arg.is_none()) {
      out = narrow ? py::array(py::array_t<std::uint16_t>(shape)) : py::array(py::array_t<std::uint32_t>(shape));
    } else {
      out = out_arg.cast<py::array>();
      const bool u16 = out.dtype().kind() == 'u' && out.itemsize() == 2, u32 = out.dtype().kind() == 'u' && out.itemsize() == 4;
      const bool fits = (u32 || (u16 && narrow)) && out.ndim() == static_cast<py::ssize_t>(lead) &&
                        std::equal(shape.begin(), shape.end(), out.shape()) &&
                        (out.flags() & py::array::c_style) && out.writeable() &&
                        reinterpret_cast<std::uintptr_t>(out.data()) % out.itemsize() == 0;
      if (!fits) {
        std::string want = "(";
        for (std::size_t d = 0; d < lead; ++d) want += std::to_string(shape[d]) + (lead == 1 ? "," : d + 1 < lead ? ", " : "");
        throw py::value_error("encode: out must be a writeable C-contiguous array of shape " + want + ") of " +
                              (narrow ? "uint16 or uint32" : "uint32") + ", got shape " + shape_text(out) + " of " +
                              dtype_text(out) + (out.writeable() ? "" : " (read-only)"));
      }
      narrow = u16;
    }
    const std::size_t n = static_cast<std::size_t>(out.size());
    const ItemWalker walker(in, lead);
    const auto stride = library_stride(in, walker, n);
    const auto* base = static_cast<const std::byte*>(in.data());
    const py::ssize_t cs = in.strides(in.ndim() - 1);
    auto* codes = static_cast<std::byte*>(out.mutable_data());
    Counted total;
    {
      py::gil_scoped_release release;
      if (stride && !narrow) {
        // The library's own call, threads and all: nothing staged.
        const std::span<std::uint32_t> dst(reinterpret_cast<std::uint32_t*>(codes), n);
        const EncodeReport r = *stride == 12
                                   ? codec_->encode(std::span<const Float3>(reinterpret_cast<const Float3*>(base), n), dst)
                                   : codec_->encode(StridedFloat3{base, static_cast<std::size_t>(*stride), n}, dst);
        total.add(r.invalid_count, r.first_invalid);
      } else if (stride) {
        // uint16 codes: the library narrows them a block at a time inside its
        // own batch.
        const std::span<std::uint16_t> dst(reinterpret_cast<std::uint16_t*>(codes), n);
        const EncodeReport r = *stride == 12
                                   ? codec_->encode(std::span<const Float3>(reinterpret_cast<const Float3*>(base), n), dst)
                                   : codec_->encode(StridedFloat3{base, static_cast<std::size_t>(*stride), n}, dst);
        total.add(r.invalid_count, r.first_invalid);
      } else if (is_float(in, 4)) {
        total = run_chunks(n, [&](std::size_t b, std::size_t e, Counted& part) {
          const std::size_t m = e - b;
          const auto staged = staging<std::uint32_t>(m);
          const std::span<std::uint32_t> dst(staged.get(), m);
          EncodeReport r;
          if (stride && *stride == 12) {
            r = codec_->encode(std::span<const Float3>(reinterpret_cast<const Float3*>(base) + b, m), dst);
          } else if (stride) {
            r = codec_->encode(StridedFloat3{base + static_cast<py::ssize_t>(b) * *stride,
                                             static_cast<std::size_t>(*stride), m}, dst);
          } else {
            const auto v = staging<Float3>(m);
            walker.walk(b, e, [&](std::size_t i, py::ssize_t off) { v[i - b] = load_float3(base + off, cs); });
            r = codec_->encode(std::span<const Float3>(v.get(), m), dst);
          }
          store_codes(codes, narrow, b, dst);
          part.add(r.invalid_count, r.invalid_count ? b + r.first_invalid : kNoIndex);
        });
      } else {
        // float64: each vector's own code, normalised in double (the
        // one-vector call), never rounded to float first.
        total = run_chunks(n, [&](std::size_t b, std::size_t e, Counted& part) {
          const auto staged = staging<std::uint32_t>(e - b);
          walker.walk(b, e, [&](std::size_t i, py::ssize_t off) {
            const auto c = codec_->encode(load_vec3(base + off, cs));
            staged[i - b] = c.value_or(0);
            if (!c) part.add(1, i);
          });
          store_codes(codes, narrow, b, std::span<const std::uint32_t>(staged.get(), e - b));
        });
      }
    }
    return py::make_tuple(out, total.invalid_count, index_or_none(total.first_invalid));
  }

  // codes (...) of an integer dtype -> out (..., 3) float32/float64;
  // returns (invalid_count, first_invalid). `out` is checked by the caller.
  py::tuple decode(const py::array& codes, py::array& out) const {
    if (codes.dtype().kind() != 'u' && codes.dtype().kind() != 'i')
      throw py::value_error("decode: expected an array of integer codes (uint16 or uint32), got " + dtype_text(codes));
    const std::size_t lead = static_cast<std::size_t>(codes.ndim());
    bool shape_ok = out.ndim() == codes.ndim() + 1 && out.shape(out.ndim() - 1) == 3;
    for (std::size_t d = 0; shape_ok && d < lead; ++d) shape_ok = out.shape(d) == codes.shape(d);
    if (!shape_ok || !(is_float(out, 4) || is_float(out, 8)) || !out.writeable())
      throw py::value_error("decode: out must be a writeable float32 or float64 array of shape " +
                            vector_shape_text(codes) +
                            ", got shape " + shape_text(out) + " of " + dtype_text(out) +
                            (out.writeable() ? "" : " (read-only)"));
    const std::size_t n = static_cast<std::size_t>(codes.size());
    const ItemWalker cw(codes, lead), ow(out, lead);
    const auto cstride = cw.single_stride();
    const bool codes_direct = codes.dtype().kind() == 'u' && codes.itemsize() == 4 && cstride &&
                              (n <= 1 || *cstride == 4) &&
                              reinterpret_cast<std::uintptr_t>(codes.data()) % 4 == 0;
    const auto ostride = library_stride(out, ow, n);
    const CodeReader reader{codes.dtype().kind(), static_cast<std::size_t>(codes.itemsize())};
    // Contiguous, aligned uint16 or uint32 codes: widened in a plain loop.
    const bool codes_plain = reader.kind == 'u' && (reader.size == 2 || reader.size == 4) && cstride &&
                             (n <= 1 || *cstride == static_cast<py::ssize_t>(reader.size)) &&
                             reinterpret_cast<std::uintptr_t>(codes.data()) % reader.size == 0;
    const auto* cbase = static_cast<const std::byte*>(codes.data());
    auto* obase = static_cast<std::byte*>(out.mutable_data());
    const py::ssize_t ocs = out.strides(out.ndim() - 1);
    Counted total;
    {
      py::gil_scoped_release release;
      if (codes_direct && ostride) {
        const std::span<const std::uint32_t> src(reinterpret_cast<const std::uint32_t*>(cbase), n);
        const DecodeReport r =
            *ostride == 12 ? codec_->decode(src, std::span<Float3>(reinterpret_cast<Float3*>(obase), n))
                           : codec_->decode(src, MutableStridedFloat3{obase, static_cast<std::size_t>(*ostride), n});
        total.add(r.invalid_count, r.first_invalid);
      } else if (codes_plain && reader.size == 2 && ostride) {
        // uint16 codes: the library widens them a block at a time inside its
        // own batch (threads and streaming stores its own), no copy here.
        const std::span<const std::uint16_t> src(reinterpret_cast<const std::uint16_t*>(cbase), n);
        const DecodeReport r =
            *ostride == 12 ? codec_->decode(src, std::span<Float3>(reinterpret_cast<Float3*>(obase), n))
                           : codec_->decode(src, MutableStridedFloat3{obase, static_cast<std::size_t>(*ostride), n});
        total.add(r.invalid_count, r.first_invalid);
      } else {
        const bool f32 = is_float(out, 4);
        total = run_chunks(n, [&](std::size_t b, std::size_t e, Counted& part) {
          const std::size_t m = e - b;
          const auto staged_buf = staging<std::uint32_t>(m);
          const std::span<std::uint32_t> staged(staged_buf.get(), m);
          std::vector<std::size_t> unreadable;  // integers that are no uint32
          if (codes_plain && reader.size == 2) {
            const auto* src = reinterpret_cast<const std::uint16_t*>(cbase) + b;
            for (std::size_t k = 0; k < m; ++k) staged[k] = src[k];
          } else if (codes_plain && reader.size == 4) {
            std::memcpy(staged.data(), reinterpret_cast<const std::uint32_t*>(cbase) + b, m * 4);
          } else {
            cw.walk(b, e, [&](std::size_t i, py::ssize_t off) {
              if (!reader.read(cbase + off, staged[i - b])) unreadable.push_back(i - b);
            });
            for (std::size_t k : unreadable) staged[k] = 0;
          }
          if (f32) {
            std::vector<Float3> v;
            DecodeReport r;
            if (ostride) {
              if (*ostride == 12)
                r = codec_->decode(staged, std::span<Float3>(reinterpret_cast<Float3*>(obase) + b, m));
              else
                r = codec_->decode(staged, MutableStridedFloat3{obase + static_cast<py::ssize_t>(b) * *ostride,
                                                                static_cast<std::size_t>(*ostride), m});
            } else {
              v.resize(m);
              r = codec_->decode(staged, std::span<Float3>(v));
            }
            // Integers outside uint32 are invalid too; merged in index order.
            std::size_t first = r.invalid_count ? r.first_invalid : kNoIndex;
            std::size_t count = r.invalid_count;
            for (std::size_t k : unreadable) {
              const Float3 zero{};
              if (ostride) std::memcpy(obase + static_cast<py::ssize_t>(b + k) * *ostride, &zero, 12);
              else v[k] = zero;
              // A code 0 that the codec rejects was counted already.
              if (codec_->is_valid(0)) ++count;
              first = std::min(first, k);
            }
            if (!ostride) {
              ow.walk(b, e, [&](std::size_t i, py::ssize_t off) {
                const Float3& f = v[i - b];
                std::memcpy(obase + off, &f.x, 4);
                std::memcpy(obase + off + ocs, &f.y, 4);
                std::memcpy(obase + off + 2 * ocs, &f.z, 4);
              });
            }
            part.add(count, count ? b + first : kNoIndex);
          } else {
            // float64: the exact direction of each code, in double.
            std::size_t u = 0;
            ow.walk(b, e, [&](std::size_t i, py::ssize_t off) {
              const bool readable = u >= unreadable.size() || unreadable[u] != i - b;
              if (!readable) ++u;
              const std::uint32_t c = staged[i - b];
              Vec3 d{};
              if (readable && codec_->is_valid(c)) d = codec_->direction(c);
              else part.add(1, i);
              std::memcpy(obase + off, &d.x, 8);
              std::memcpy(obase + off + ocs, &d.y, 8);
              std::memcpy(obase + off + 2 * ocs, &d.z, 8);
            });
          }
        });
      }
    }
    return py::make_tuple(total.invalid_count, index_or_none(total.first_invalid));
  }

 private:
  static void store_codes(std::byte* codes, bool narrow, std::size_t b, std::span<const std::uint32_t> staged) {
    if (narrow) {
      auto* d = reinterpret_cast<std::uint16_t*>(codes) + b;
      for (std::size_t i = 0; i < staged.size(); ++i) d[i] = static_cast<std::uint16_t>(staged[i]);
    } else {
      std::memcpy(reinterpret_cast<std::uint32_t*>(codes) + b, staged.data(), staged.size_bytes());
    }
  }

  std::unique_ptr<Codec> codec_;
};

py::dict choice_dict(const CodecChoice& c) {
  py::dict d;
  d["method"] = c.spec.method;
  d["base"] = c.spec.base;
  d["bits"] = c.spec.bits;
  d["error_bound"] = c.error_bound;
  d["table_free"] = c.table_free;
  return d;
}

// A mesh's numbers as NumPy arrays (copies: the Mesh keeps its own types).
py::array_t<double> positions_array(const Mesh& m) {
  const std::vector<Vec3> p = m.positions();
  py::array_t<double> a({static_cast<py::ssize_t>(p.size()), py::ssize_t{3}});
  std::memcpy(a.mutable_data(), p.data(), p.size() * sizeof(Vec3));
  return a;
}

py::object normals_array(const Mesh& m) {
  if (!m.has_normals()) return py::none();
  const std::vector<Float3> n = m.normals();
  py::array_t<float> a({static_cast<py::ssize_t>(n.size()), py::ssize_t{3}});
  std::memcpy(a.mutable_data(), n.data(), n.size() * sizeof(Float3));
  return a;
}

py::array_t<std::uint32_t> triangles_array(const Mesh& m) {
  const MeshTriangles t = m.triangles();
  py::array_t<std::uint32_t> a({static_cast<py::ssize_t>(t.vertices.size()), py::ssize_t{3}});
  std::memcpy(a.mutable_data(), t.vertices.data(), t.vertices.size() * 12);
  return a;
}

// (N, 3) float32 C-contiguous, the layout write_npk and set_normals take.
std::vector<Float3> float3_vector(const py::array& a, const char* what) {
  if (a.ndim() != 2 || a.shape(1) != 3 || !(is_float(a, 4) || is_float(a, 8)))
    throw py::value_error(std::string(what) + ": expected an array of shape (N, 3) of float32 or float64, got shape " +
                          shape_text(a) + " of " + dtype_text(a));
  const auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  std::vector<Float3> v(static_cast<std::size_t>(a.shape(0)));
  std::memcpy(static_cast<void*>(v.data()), f.data(), v.size() * sizeof(Float3));
  return v;
}

py::array_t<float> float3_array(const std::vector<Float3>& v) {
  py::array_t<float> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(Float3));
  return a;
}

py::dict info_dict(const NpkInfo& i) {
  py::dict d;
  d["version"] = i.version;
  d["method"] = i.spec.method;
  d["base"] = i.spec.base;
  d["bits"] = i.spec.bits;
  d["codec"] = i.spec.name();
  d["error_bound"] = i.error_bound;
  d["normal_count"] = i.normal_count;
  d["invalid_count"] = i.invalid_count;
  d["has_mesh"] = i.has_mesh;
  d["normals_computed"] = i.normals_computed;
  d["file_bytes"] = i.file_bytes;
  d["decode_memory"] = i.decode_memory;
  py::list sections;
  for (const NpkSection& s : i.sections) {
    py::dict e;
    e["tag"] = s.tag;
    e["offset"] = s.offset;
    e["stored_bytes"] = s.stored_bytes;
    e["raw_bytes"] = s.raw_bytes;
    e["zstd"] = s.zstd;
    sections.append(e);
  }
  d["sections"] = sections;
  if (i.vectors) {
    py::dict v;
    v["name"] = i.vectors->name();
    v["scale"] = i.vectors->scale == MagnitudeScale::logarithmic ? "log" : "linear";
    v["magnitude_bits"] = i.vectors->magnitude_bits;
    v["min_magnitude"] = i.vectors->min_magnitude;
    v["max_magnitude"] = i.vectors->max_magnitude;
    v["magnitude_step"] = i.vectors->magnitude_step;
    d["vectors"] = v;
  }
  return d;
}

std::span<const std::byte> byte_span(const py::bytes& b) {
  const std::string_view v(PyBytes_AS_STRING(b.ptr()), static_cast<std::size_t>(PyBytes_GET_SIZE(b.ptr())));
  return std::as_bytes(std::span<const char>(v.data(), v.size()));
}

NpkReadOptions read_options(std::uint64_t max_memory, unsigned max_bits) {
  NpkReadOptions o;
  o.max_memory = max_memory;
  o.max_bits = max_bits;
  return o;
}

MeshFormat parse_format(const std::string& f) {
  if (f == "auto") return MeshFormat::automatic;
  if (f == "ply") return MeshFormat::ply;
  if (f == "off") return MeshFormat::off;
  if (f == "obj") return MeshFormat::obj;
  throw py::value_error("mesh format must be 'auto', 'ply', 'off' or 'obj', got '" + f + "'");
}

}  // namespace

void bind_vectors(py::module_& m);  // vector_bindings.cpp

PYBIND11_MODULE(_normpack, m) {
  m.doc() = "normpack's C++ binding; use the package normpack, which documents it.";
  // The library's bad-input errors are std::invalid_argument (MeshError and
  // NpkError among them): ValueError, as pybind11 maps it, with the
  // library's message naming what and where.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<PyCodec>(m, "_Codec")
      .def(py::init([](std::string method, std::string base, unsigned bits) {
             return std::make_unique<PyCodec>(CodecSpec{std::move(method), std::move(base), bits});
           }),
           // A table codec builds 2^bits directions here (seconds at 24 bits).
           py::arg("method"), py::arg("base"), py::arg("bits"), py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("method", [](const PyCodec& c) { return c.codec().method(); })
      .def_property_readonly("base", [](const PyCodec& c) { return c.codec().base(); })
      .def_property_readonly("name", [](const PyCodec& c) { return c.codec().name(); })
      .def_property_readonly("bits", [](const PyCodec& c) { return c.codec().bits(); })
      .def_property_readonly("unique_normals", [](const PyCodec& c) { return c.codec().unique_normals(); })
      .def_property_readonly("error_bound", [](const PyCodec& c) {
        py::gil_scoped_release release;  // O(codes) on a large budget's first call
        return c.codec().error_bound();
      })
      .def_property_readonly("float_allowance", [](const PyCodec& c) { return c.codec().float_allowance(); })
      .def_property_readonly("encodes_nearest", [](const PyCodec& c) { return c.codec().encodes_nearest(); })
      .def_property_readonly("bound_covers_encoder", [](const PyCodec& c) { return c.codec().bound_covers_encoder(); })
      .def("is_valid", [](const PyCodec& c, std::uint32_t code) { return c.codec().is_valid(code); })
      .def("encode", &PyCodec::encode, py::arg("vectors"), py::arg("out") = py::none())
      .def("decode", &PyCodec::decode);

  bind_vectors(m);
  m.def("set_batch_threads", &set_batch_threads, py::arg("threads"));
  m.def("batch_threads", &batch_threads);
  m.def("best_codec", [](unsigned bits, bool table_free) -> py::object {
    const auto c = best_codec(bits, table_free);
    return c ? py::object(choice_dict(*c)) : py::object(py::none());
  });
  m.def("fewest_bits_for_error", [](double rad, bool table_free) -> py::object {
    const auto c = fewest_bits_for_error(rad, table_free);
    return c ? py::object(choice_dict(*c)) : py::object(py::none());
  });
  m.def("codec_methods", [] {
    py::list l;
    for (const MethodInfo& i : codec_methods()) l.append(py::make_tuple(i.name, i.takes_base, i.summary));
    return l;
  });
  m.attr("frontier_min_bits") = kFrontierMinBits;
  m.attr("frontier_max_bits") = kFrontierMaxBits;
  m.attr("version") = std::string(NORMPACK_VERSION_STRING);

  py::class_<Mesh>(m, "_Mesh")
      .def_property_readonly("source_name", [](const Mesh& x) { return x.source_name; })
      .def_property_readonly("vertex_count", &Mesh::vertex_count)
      .def_property_readonly("has_normals", &Mesh::has_normals)
      .def_property_readonly("unusable_normals", &Mesh::unusable_normals)
      .def_property_readonly("not_kept", [](const Mesh& x) { return x.not_kept; })
      .def_property_readonly("elements", [](const Mesh& x) {
        py::list l;
        for (const MeshElement& e : x.elements) {
          py::list props;
          for (const MeshProperty& p : e.properties) props.append(p.name);
          l.append(py::make_tuple(e.name, e.count, props));
        }
        return l;
      })
      .def("positions", [](const Mesh& x) { return positions_array(x); })
      .def("normals", [](const Mesh& x) { return normals_array(x); })
      .def("triangles", [](const Mesh& x) { return triangles_array(x); })
      .def("set_normals", [](Mesh& x, const py::array& a) { x.set_normals(float3_vector(a, "set_normals")); })
      .def("computed_normals", [](const Mesh& x, const std::string& weighting) {
        if (weighting != "area" && weighting != "angle")
          throw py::value_error("weighting must be 'area' or 'angle', got '" + weighting + "'");
        const VertexNormals v =
            compute_vertex_normals(x, weighting == "area" ? NormalWeighting::area : NormalWeighting::angle);
        return py::make_tuple(float3_array(v.normals), v.degenerate_faces, v.zero_normal_vertices);
      })
      .def("ply_bytes", [](const Mesh& x, const std::string& encoding) {
        PlyEncoding e = x.ply_encoding;
        if (encoding == "ascii") e = PlyEncoding::ascii;
        else if (encoding == "binary_little_endian") e = PlyEncoding::binary_little_endian;
        else if (encoding == "binary_big_endian") e = PlyEncoding::binary_big_endian;
        else if (encoding != "")
          throw py::value_error("PLY encoding must be 'ascii', 'binary_little_endian' or 'binary_big_endian', got '" +
                                encoding + "'");
        return py::bytes(write_ply_to_string(x, e));
      })
      .def("write", [](const Mesh& x, const std::filesystem::path& path) {
        py::gil_scoped_release release;
        write_mesh(x, path);
      });

  m.def("read_mesh", [](const std::filesystem::path& path, const std::string& format) {
    const MeshFormat f = parse_format(format);
    py::gil_scoped_release release;
    return read_mesh(path, f);
  });
  m.def("read_mesh_from_memory", [](const py::bytes& bytes, const std::string& name, const std::string& format) {
    const MeshFormat f = parse_format(format);
    return read_mesh_from_memory(std::string_view(PyBytes_AS_STRING(bytes.ptr()), PyBytes_GET_SIZE(bytes.ptr())),
                                 name, f);
  });

  // .npk bytes in memory; the package writes them to disk atomically.
  m.def("npk_bytes_from_normals", [](const PyCodec& c, const py::array& normals, bool zstd, int level) {
    const std::vector<Float3> v = float3_vector(normals, "save_npk");
    NpkWriteOptions o;
    o.zstd = zstd;
    o.zstd_level = level;
    std::vector<std::byte> b;
    {
      py::gil_scoped_release release;
      b = write_npk(c.codec(), v, o);
    }
    return py::bytes(reinterpret_cast<const char*>(b.data()), b.size());
  });
  m.def("npk_bytes_from_mesh", [](const PyCodec& c, const Mesh& mesh, const py::object& computed, bool with_mesh,
                                  bool zstd, int level) {
    std::vector<Float3> v;
    if (!computed.is_none()) v = float3_vector(computed.cast<py::array>(), "save_npk");
    NpkWriteOptions o;
    o.zstd = zstd;
    o.zstd_level = level;
    std::vector<std::byte> b;
    {
      py::gil_scoped_release release;
      b = write_npk(c.codec(), mesh, v, with_mesh, o);
    }
    return py::bytes(reinterpret_cast<const char*>(b.data()), b.size());
  });
  m.def("inspect_npk", [](const py::bytes& bytes, std::uint64_t max_memory, unsigned max_bits) {
    return info_dict(inspect_npk(byte_span(bytes), read_options(max_memory, max_bits)));
  });
  m.def("read_npk", [](const py::bytes& bytes, std::uint64_t max_memory, unsigned max_bits) {
    NpkContent c;
    {
      py::gil_scoped_release release;
      c = read_npk(byte_span(bytes), read_options(max_memory, max_bits));
    }
    py::array_t<std::int64_t> invalid(static_cast<py::ssize_t>(c.invalid.size()));
    for (std::size_t i = 0; i < c.invalid.size(); ++i) invalid.mutable_at(i) = static_cast<std::int64_t>(c.invalid[i]);
    py::object mesh = py::none();
    if (c.mesh) mesh = py::cast(std::move(*c.mesh));
    return py::make_tuple(info_dict(c.info), float3_array(c.normals), invalid, mesh);
  });
  m.attr("npk_default_max_memory") = NpkReadOptions{}.max_memory;

  // bench/python_bench.py's yardstick: the library's own span calls on the
  // same buffers, timed here, so that a Python call and the C++ call it wraps
  // alternate in one process on one codec (whose adaptive paths then match).
  // The library's encode call into these codes (uint16 or uint32, as given),
  // timed in C++: the yardstick of the binding's own encode overhead.
  m.def("_time_library_encode", [](const PyCodec& c, const py::array_t<float, py::array::c_style>& vectors,
                                   py::array& codes) {
    const std::size_t n = static_cast<std::size_t>(codes.size());
    if (vectors.size() != static_cast<py::ssize_t>(3 * n) || !(codes.flags() & py::array::c_style) ||
        !codes.writeable() || codes.dtype().kind() != 'u' || (codes.itemsize() != 2 && codes.itemsize() != 4))
      throw py::value_error("_time_library_encode: 3 floats per code, and writeable C-ordered uint16 or uint32 codes");
    const std::span<const Float3> in(reinterpret_cast<const Float3*>(vectors.data()), n);
    const bool narrow = codes.itemsize() == 2;
    void* data = codes.mutable_data();
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    if (narrow) c.codec().encode(in, std::span<std::uint16_t>(static_cast<std::uint16_t*>(data), n));
    else c.codec().encode(in, std::span<std::uint32_t>(static_cast<std::uint32_t*>(data), n));
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  // The library's decode call on these codes (uint16 or uint32, as given),
  // timed in C++: the yardstick of the binding's own decode overhead.
  m.def("_time_library_decode", [](const PyCodec& c, const py::array& codes, py::array_t<float, py::array::c_style>& out) {
    const std::size_t n = static_cast<std::size_t>(codes.size());
    if (out.size() != static_cast<py::ssize_t>(3 * n) || !(codes.flags() & py::array::c_style) ||
        codes.dtype().kind() != 'u' || (codes.itemsize() != 2 && codes.itemsize() != 4))
      throw py::value_error("_time_library_decode: C-ordered uint16 or uint32 codes, and 3 floats per code");
    const std::span<Float3> back(reinterpret_cast<Float3*>(out.mutable_data()), n);
    const bool narrow = codes.itemsize() == 2;
    const void* data = codes.data();
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    if (narrow) c.codec().decode(std::span<const std::uint16_t>(static_cast<const std::uint16_t*>(data), n), back);
    else c.codec().decode(std::span<const std::uint32_t>(static_cast<const std::uint32_t*>(data), n), back);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  m.def("_time_library_calls", [](const PyCodec& c, const py::array_t<float, py::array::c_style>& vectors,
                                  py::array_t<std::uint32_t, py::array::c_style>& codes,
                                  py::array_t<float, py::array::c_style>& out) {
    const std::size_t n = static_cast<std::size_t>(codes.size());
    if (vectors.size() != static_cast<py::ssize_t>(3 * n) || out.size() != static_cast<py::ssize_t>(3 * n))
      throw py::value_error("_time_library_calls: vectors and out must hold 3 floats per code");
    const std::span<const Float3> in(reinterpret_cast<const Float3*>(vectors.data()), n);
    const std::span<std::uint32_t> cs(codes.mutable_data(), n);
    const std::span<Float3> back(reinterpret_cast<Float3*>(out.mutable_data()), n);
    py::gil_scoped_release release;
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    c.codec().encode(in, cs);
    const auto t1 = Clock::now();
    c.codec().decode(std::span<const std::uint32_t>(cs), back);
    const auto t2 = Clock::now();
    return std::make_pair(std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count());
  });
}
