// The HDF5 filter plugin: HDF5's callbacks (can_apply, set_local, the
// filter) around the chunk codec, and the plugin entry points HDF5 looks up
// when it loads the library from HDF5_PLUGIN_PATH. No C++ exception crosses
// into HDF5: each callback turns one into an HDF5 error and a failure return.
#include "normpack/h5z_normpack.h"

#include <H5PLextern.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include <normpack/frontier.hpp>
#include <normpack/vector_codec.hpp>

#include "chunk_codec.hpp"

namespace {

using normpack::Codec;
using normpack::h5::ChunkError;

std::atomic<unsigned long long> g_chunks_decoded{0};

void push_error(const char* func, hid_t minor, const std::string& msg) {
  H5Epush2(H5E_DEFAULT, __FILE__, func, __LINE__, H5E_ERR_CLS, H5E_PLINE, minor, "%s", msg.c_str());
}

double get_double(const unsigned* w) {
  const std::uint64_t bits = std::uint64_t{w[0]} | std::uint64_t{w[1]} << 32;
  return std::bit_cast<double>(bits);
}
void put_double(unsigned* w, double d) {
  const auto bits = std::bit_cast<std::uint64_t>(d);
  w[0] = unsigned(bits & 0xffffffffu);
  w[1] = unsigned(bits >> 32);
}

// The numbers of methods and bases in cd_values. Files keep them: entries
// are only ever appended (tests/hdf5 fails when the library has a method or
// base missing here).
constexpr const char* kMethods[] = {
    nullptr,  // 0: none
    "subdivision", "barycentric", "dense-barycentric", "geodesic", "table", "bifs", "healpix", "cube",
    "spherical", "deering", "octahedron", "3dmc", "pnorms", "projection", "octahedral", "octahedral-precise",
    "fibonacci",
};
constexpr const char* kBases[] = {
    "",  // 0: a method without a base
    "tetrahedron", "cube", "octahedron", "dodecahedron", "icosahedron", "truncated-tetrahedron", "cuboctahedron",
    "truncated-cube", "truncated-octahedron", "rhombicuboctahedron", "truncated-cuboctahedron", "snub-cube",
    "icosidodecahedron", "truncated-dodecahedron", "truncated-icosahedron", "rhombicosidodecahedron",
    "truncated-icosidodecahedron", "snub-dodecahedron", "triakis-tetrahedron", "rhombic-dodecahedron",
    "triakis-octahedron", "tetrakis-hexahedron", "deltoidal-icositetrahedron", "disdyakis-dodecahedron",
    "pentagonal-icositetrahedron", "rhombic-triacontahedron", "triakis-icosahedron", "pentakis-dodecahedron",
    "deltoidal-hexecontahedron", "disdyakis-triacontahedron", "pentagonal-hexecontahedron", "covering-17-normpack",
    "covering-17", "covering-34-normpack", "covering-34", "covering-65", "covering-130", "lattice-70", "lattice-115",
};
constexpr unsigned kMethodCount = sizeof kMethods / sizeof kMethods[0];
constexpr unsigned kBaseCount = sizeof kBases / sizeof kBases[0];

template <std::size_t N>
unsigned number_of(const char* const (&table)[N], const std::string& name) {
  for (unsigned i = 0; i < N; ++i)
    if (table[i] != nullptr && name == table[i]) return i;
  return N;
}

// The codec name (Codec::name()) of cd_values' bits, method and base words.
std::string codec_name_of(unsigned bits, unsigned method, unsigned base) {
  if (method == 0 || method >= kMethodCount)
    throw ChunkError("normpack: method number " + std::to_string(method) + " (word 6) is not one this filter knows (1 to " +
                     std::to_string(kMethodCount - 1) + ")");
  if (base >= kBaseCount)
    throw ChunkError("normpack: base number " + std::to_string(base) + " (word 7) is not one this filter knows (0 to " +
                     std::to_string(kBaseCount - 1) + ")");
  std::string name = kMethods[method];
  if (base != 0) name += std::string(":") + kBases[base];
  return name + ":" + std::to_string(bits);
}

// A codec's numbers, or a ChunkError for a method or base not in the tables.
void numbers_of(const Codec& codec, unsigned& method, unsigned& base) {
  method = number_of(kMethods, codec.method());
  base = number_of(kBases, codec.base());
  if (method >= kMethodCount || base >= kBaseCount)
    throw ChunkError("normpack: codec " + codec.name() + " has a method or base without a number in this filter's tables");
}

// Vector mode's resolved words (H5Z_NORMPACK_BY_VECTOR_SPEC) to a spec, and
// back.
normpack::VectorCodecSpec vector_spec_of(const unsigned* cd) {
  normpack::VectorCodecSpec spec;
  const std::string direction =
      codec_name_of(cd[H5Z_NORMPACK_CD_BITS], cd[H5Z_NORMPACK_CD_METHOD], cd[H5Z_NORMPACK_CD_BASE]);
  const std::size_t first = direction.find(':'), last = direction.rfind(':');
  spec.direction = {direction.substr(0, first), first == last ? "" : direction.substr(first + 1, last - first - 1),
                    cd[H5Z_NORMPACK_CD_BITS]};
  const unsigned scale = cd[H5Z_NORMPACK_CD_VSCALE] & 0xff;
  if (scale != 1 && scale != 2)
    throw ChunkError("normpack: magnitude scale " + std::to_string(scale) + " (word 8, low byte; want 1 log, 2 linear)");
  spec.scale = static_cast<normpack::MagnitudeScale>(scale);
  spec.magnitude_bits = cd[H5Z_NORMPACK_CD_VSCALE] >> 8;
  spec.min_magnitude = get_double(&cd[H5Z_NORMPACK_CD_VLO]);
  spec.max_magnitude = get_double(&cd[H5Z_NORMPACK_CD_VHI]);
  spec.magnitude_step = get_double(&cd[H5Z_NORMPACK_CD_VSTEP]);
  return spec;
}

// The element's float type: the type itself, or an array[3]'s base. Returns
// a negative id (and says why in `why`) when neither is a native float.
struct Element {
  unsigned size = 0;
  bool array3 = false;
};
bool element_of(hid_t type, Element& e, std::string& why) {
  hid_t base = type;
  bool close = false;
  if (H5Tget_class(type) == H5T_ARRAY) {
    hsize_t dims[H5S_MAX_RANK];
    const int rank = H5Tget_array_ndims(type);
    if (rank != 1 || H5Tget_array_dims2(type, dims) < 0 || dims[0] != 3) {
      why = "an array element type must be array[3] of float32 or float64";
      return false;
    }
    base = H5Tget_super(type);
    close = true;
    e.array3 = true;
  }
  bool ok = false;
  if (H5Tget_class(base) != H5T_FLOAT) {
    why = "the element type is not floating point (want float32 or float64, or array[3] of them)";
  } else if (H5Tequal(base, H5T_NATIVE_FLOAT) > 0) {
    e.size = 4, ok = true;
  } else if (H5Tequal(base, H5T_NATIVE_DOUBLE) > 0) {
    e.size = 8, ok = true;
  } else {
    why = "the element type is a float other than native float32 or float64 (byte order or precision)";
  }
  if (close) H5Tclose(base);
  return ok;
}

// Refusals return -1, an error, not 0: HDF5 silently drops an optional
// filter whose can_apply says 0, and h5py adds every plugin filter as
// optional; the dataset would be written uncompressed without a word.
// HDF5 hands can_apply (and set_local) a dataspace of the chunk's shape,
// not the dataset's: a chunk of 3 across a wider last dimension cannot be
// told from whole 3-vectors here (docs/hdf5.md, "Limits").
htri_t can_apply(hid_t dcpl, hid_t type, hid_t /*chunk_space*/) {
  try {
    Element e;
    std::string why;
    if (!element_of(type, e, why)) {
      push_error("H5Z_normpack_can_apply", H5E_BADTYPE, "normpack filter: " + why);
      return -1;
    }
    if (!e.array3) {
      hsize_t dims[H5S_MAX_RANK];
      const int rank = H5Pget_chunk(dcpl, H5S_MAX_RANK, dims);
      if (rank < 1 || dims[rank - 1] != 3) {
        push_error("H5Z_normpack_can_apply", H5E_BADVALUE,
                   "normpack filter: the chunk's fastest-varying dimension is " +
                       (rank < 1 ? std::string("unknown") : std::to_string(dims[rank - 1])) +
                       ", not 3: each chunk must hold whole 3-vectors (or use an array[3] element type)");
        return -1;
      }
    }
    return 1;
  } catch (...) {
    push_error("H5Z_normpack_can_apply", H5E_CANTINIT, "normpack filter: unexpected failure");
    return -1;
  }
}

// The caller's request (cd_values words 0-2 and those they name) resolved to
// a codec; every word written back, so that a file says how it was coded.
herr_t set_local(hid_t dcpl, hid_t type, hid_t /*space*/) {
  try {
    unsigned flags = 0;
    std::size_t n = 16;
    unsigned raw[16] = {};  // h5py reads at most 16 words: no layout has more
    unsigned filter_config = 0;
    if (H5Pget_filter_by_id2(dcpl, H5Z_FILTER_NORMPACK, &flags, &n, raw, 0, nullptr, &filter_config) < 0)
      throw ChunkError("normpack: cannot read the filter's cd_values");
    if (n > H5Z_NORMPACK_CD_NELMTS_VECTOR)
      throw ChunkError("normpack: " + std::to_string(n) + " cd_values; the layouts have at most " +
                       std::to_string(H5Z_NORMPACK_CD_NELMTS_VECTOR));
    std::vector<unsigned> in(raw, raw + n);
    if (in.size() < 3)
      throw ChunkError("normpack: cd_values need at least 3 words (version, mode, request kind); got " +
                       std::to_string(in.size()));
    if (in[0] != H5Z_NORMPACK_CD_VERSION)
      throw ChunkError("normpack: cd_values version " + std::to_string(in[0]) + " (word 0); this filter knows 1");
    if (in[1] != H5Z_NORMPACK_MODE_UNIT && in[1] != H5Z_NORMPACK_MODE_VECTOR)
      throw ChunkError("normpack: unknown mode " + std::to_string(in[1]) +
                       " (word 1; want 0 unit normals, 1 vectors)");
    in.resize(H5Z_NORMPACK_CD_NELMTS_VECTOR, 0);

    Element e;
    std::string why;
    if (!element_of(type, e, why)) throw ChunkError("normpack filter: " + why);
    hsize_t dims[H5S_MAX_RANK];
    const int rank = H5Pget_chunk(dcpl, H5S_MAX_RANK, dims);
    if (rank < 1) throw ChunkError("normpack: the dataset is not chunked");
    std::uint64_t values = e.array3 ? 3 : 1;
    for (int i = 0; i < rank; ++i) values *= dims[i];
    const std::uint64_t vectors = values / 3;
    if (vectors == 0 || vectors > 0xffffffffu) throw ChunkError("normpack: chunk of " + std::to_string(vectors) + " vectors");

    constexpr double kDeg = 180.0 / std::numbers::pi;
    const unsigned kind = in[2];
    if (in[1] == H5Z_NORMPACK_MODE_VECTOR) {
      if (e.size != 4)
        throw ChunkError("normpack: vector mode codes float32 datasets only (its bounds are a float32 round trip's)");
      normpack::VectorCodecSpec spec;
      if (kind == H5Z_NORMPACK_BY_VECTOR_TARGETS) {
        normpack::VectorTargets t;
        t.min_magnitude = get_double(&in[H5Z_NORMPACK_CD_VT_LO]);
        t.max_magnitude = get_double(&in[H5Z_NORMPACK_CD_VT_HI]);
        t.table_free_only = true;
        const unsigned which = in[H5Z_NORMPACK_CD_VT_WHICH];
        const auto target = [&](unsigned bit) -> std::optional<double> {
          if (!(which & (1u << bit))) return std::nullopt;
          return double(std::bit_cast<float>(in[H5Z_NORMPACK_CD_VT_VALUES + bit]));
        };
        t.max_angle_deg = target(0);
        t.max_rel_magnitude = target(1);
        t.max_abs_error = target(2);
        t.max_rel_error = target(3);
        if ((which & 0xf) == 0 || (which & ~0xfu) != 0)
          throw ChunkError("normpack: vector targets word 5 = " + std::to_string(which) +
                           "; want bits 0-3 (angle, relative magnitude, absolute error, relative error), at least one");
        std::optional<normpack::VectorCodecSpec> found;
        try {
          found = normpack::fewest_bits_for_vectors(t);
        } catch (const std::invalid_argument& ex) {
          throw ChunkError(std::string("normpack: vector targets: ") + ex.what());
        }
        if (!found) throw ChunkError("normpack: no vector codec (up to 32 direction and 20 magnitude bits) meets the targets over the range");
        spec = *found;
      } else if (kind == H5Z_NORMPACK_BY_VECTOR_SPEC) {
        spec = vector_spec_of(in.data());
      } else {
        throw ChunkError("normpack: unknown vector request kind " + std::to_string(kind) +
                         " (word 2; want 3 targets, 4 a codec spec)");
      }
      const auto codec = normpack::h5::vector_codec_for(spec);
      std::vector<unsigned> cd(H5Z_NORMPACK_CD_NELMTS_VECTOR, 0);
      cd[0] = H5Z_NORMPACK_CD_VERSION;
      cd[1] = H5Z_NORMPACK_MODE_VECTOR;
      cd[2] = H5Z_NORMPACK_BY_VECTOR_SPEC;
      cd[H5Z_NORMPACK_CD_ELEM_SIZE] = 4;
      cd[H5Z_NORMPACK_CD_CHUNK_VECTORS] = unsigned(vectors);
      cd[H5Z_NORMPACK_CD_BITS] = codec->direction_bits();
      numbers_of(codec->direction(), cd[H5Z_NORMPACK_CD_METHOD], cd[H5Z_NORMPACK_CD_BASE]);
      const auto& cs = codec->spec();
      cd[H5Z_NORMPACK_CD_VSCALE] = unsigned(cs.scale) | cs.magnitude_bits << 8;
      put_double(&cd[H5Z_NORMPACK_CD_VLO], cs.min_magnitude);
      put_double(&cd[H5Z_NORMPACK_CD_VHI], cs.max_magnitude);
      put_double(&cd[H5Z_NORMPACK_CD_VSTEP], cs.magnitude_step);
      if (H5Pmodify_filter(dcpl, H5Z_FILTER_NORMPACK, flags, cd.size(), cd.data()) < 0)
        throw ChunkError("normpack: cannot store the resolved cd_values");
      return 0;
    }
    double target_deg = 0;
    std::string name;
    if (kind == H5Z_NORMPACK_BY_MAX_ERROR) {
      target_deg = get_double(&in[H5Z_NORMPACK_CD_TARGET]);
      if (!(target_deg > 0) || !std::isfinite(target_deg))
        throw ChunkError("normpack: target error " + std::to_string(target_deg) +
                         " degrees (words 10,11); want a positive finite number");
      const auto choice = normpack::fewest_bits_for_error(target_deg / kDeg, true);
      if (!choice)
        throw ChunkError("normpack: no codec of up to 32 bits reaches " + std::to_string(target_deg) + " degrees");
      // The frontier's bound is geometric; a float round trip adds the
      // codec's float allowance, so step up until both together fit.
      for (unsigned bits = choice->spec.bits; bits <= normpack::kFrontierMaxBits && name.empty(); ++bits) {
        const auto c = normpack::best_codec(bits, true);
        if (!c) continue;
        const auto codec = normpack::h5::codec_for(c->spec.name());
        if ((codec->error_bound() + codec->float_allowance()) * kDeg <= target_deg) name = codec->name();
      }
      if (name.empty())
        throw ChunkError("normpack: no codec of up to 32 bits reaches " + std::to_string(target_deg) +
                         " degrees with float rounding");
    } else if (kind == H5Z_NORMPACK_BY_BITS) {
      const unsigned bits = in[H5Z_NORMPACK_CD_BITS];
      const auto c = normpack::best_codec(bits, true);
      if (!c)
        throw ChunkError("normpack: " + std::to_string(bits) + " bits (word 5); want " +
                         std::to_string(normpack::kFrontierMinBits) + " to " + std::to_string(normpack::kFrontierMaxBits));
      name = normpack::h5::codec_for(c->spec.name())->name();
    } else if (kind == H5Z_NORMPACK_BY_CODEC) {
      name = normpack::h5::codec_for(codec_name_of(in[H5Z_NORMPACK_CD_BITS], in[H5Z_NORMPACK_CD_METHOD],
                                                   in[H5Z_NORMPACK_CD_BASE]))
                 ->name();
    } else {
      throw ChunkError("normpack: unknown request kind " + std::to_string(kind) +
                       " (word 2; want 0 target degrees, 1 bits, 2 codec)");
    }
    const auto codec = normpack::h5::codec_for(name);
    if (!codec->bound_covers_encoder())
      throw ChunkError("normpack: codec " + name + " keeps a published encoder that its certified bound does not "
                       "cover (docs/methods.md); the filter takes only codecs whose bound holds for what they write");

    std::vector<unsigned> cd(H5Z_NORMPACK_CD_NELMTS, 0);
    cd[0] = H5Z_NORMPACK_CD_VERSION;
    cd[1] = H5Z_NORMPACK_MODE_UNIT;
    cd[2] = kind;
    cd[H5Z_NORMPACK_CD_ELEM_SIZE] = e.size;
    cd[H5Z_NORMPACK_CD_CHUNK_VECTORS] = unsigned(vectors);
    cd[H5Z_NORMPACK_CD_BITS] = codec->bits();
    numbers_of(*codec, cd[H5Z_NORMPACK_CD_METHOD], cd[H5Z_NORMPACK_CD_BASE]);
    put_double(&cd[H5Z_NORMPACK_CD_BOUND], (codec->error_bound() + codec->float_allowance()) * kDeg);
    put_double(&cd[H5Z_NORMPACK_CD_TARGET], target_deg);
    if (H5Pmodify_filter(dcpl, H5Z_FILTER_NORMPACK, flags, cd.size(), cd.data()) < 0)
      throw ChunkError("normpack: cannot store the resolved cd_values");
    return 0;
  } catch (const std::exception& ex) {
    push_error("H5Z_normpack_set_local", H5E_CANTINIT, ex.what());
    return -1;
  } catch (...) {
    push_error("H5Z_normpack_set_local", H5E_CANTINIT, "normpack filter: unexpected failure");
    return -1;
  }
}

// Replaces HDF5's buffer with one of out_size bytes that `fill` writes
// (H5allocate_memory: HDF5 frees it with H5free_memory).
std::size_t hand_back(std::size_t out_size, const std::function<void(std::byte*)>& fill, std::size_t* buf_size,
                      void** buf) {
  void* out = H5allocate_memory(out_size, false);
  if (out == nullptr) throw ChunkError("normpack: cannot allocate " + std::to_string(out_size) + " bytes");
  try {
    fill(static_cast<std::byte*>(out));
  } catch (...) {
    H5free_memory(out);
    throw;
  }
  H5free_memory(*buf);
  *buf = out;
  *buf_size = out_size;
  return out_size;
}

std::size_t vector_filter(unsigned flags, std::size_t cd_nelmts, const unsigned cd_values[], std::size_t nbytes,
                          std::size_t* buf_size, void** buf) {
  if (cd_nelmts != H5Z_NORMPACK_CD_NELMTS_VECTOR || cd_values[2] != H5Z_NORMPACK_BY_VECTOR_SPEC ||
      cd_values[H5Z_NORMPACK_CD_ELEM_SIZE] != 4)
    throw ChunkError("normpack: the dataset's cd_values are not the version-1 vector layout (" +
                     std::to_string(cd_nelmts) + " words)");
  const auto codec = normpack::h5::vector_codec_for(vector_spec_of(cd_values));
  const std::uint64_t vectors = cd_values[H5Z_NORMPACK_CD_CHUNK_VECTORS];
  const auto bytes = std::span(static_cast<const std::byte*>(*buf), nbytes);
  if (flags & H5Z_FLAG_REVERSE) {
    const auto info = normpack::h5::inspect_chunk(bytes);
    const auto& want = codec->spec();
    const auto& got = info.vector_spec;
    if (info.mode != H5Z_NORMPACK_MODE_VECTOR || info.count != vectors || info.codec_name != codec->direction().name() ||
        got.scale != want.scale || got.magnitude_bits != want.magnitude_bits ||
        std::bit_cast<std::uint64_t>(got.min_magnitude) != std::bit_cast<std::uint64_t>(want.min_magnitude) ||
        std::bit_cast<std::uint64_t>(got.max_magnitude) != std::bit_cast<std::uint64_t>(want.max_magnitude) ||
        std::bit_cast<std::uint64_t>(got.magnitude_step) != std::bit_cast<std::uint64_t>(want.magnitude_step))
      throw ChunkError("normpack: a chunk of " + std::to_string(info.count) + " vectors of " +
                       (info.mode == H5Z_NORMPACK_MODE_VECTOR ? got.name() : info.codec_name) + " in a dataset of " +
                       std::to_string(vectors) + " vectors a chunk of " + want.name());
    if (info.count > (std::uint64_t{1} << 32) / 12)
      throw ChunkError("normpack: a chunk of " + std::to_string(info.count) + " vectors is over HDF5's 4 GiB chunks");
    const std::size_t size = info.count * 12;
    const std::size_t n = hand_back(
        size,
        [&](std::byte* out) { normpack::h5::decode_vector_chunk(bytes, info, *codec, std::span(out, size)); },
        buf_size, buf);
    g_chunks_decoded.fetch_add(1, std::memory_order_relaxed);
    return n;
  }
  if (nbytes % 12 != 0)
    throw ChunkError("normpack: a chunk of " + std::to_string(nbytes) + " bytes is not whole float32 3-vectors");
  const auto encoded = normpack::h5::encode_vector_chunk(*codec, *buf, nbytes / 12);
  return hand_back(
      encoded.size(), [&](std::byte* out) { std::memcpy(out, encoded.data(), encoded.size()); }, buf_size, buf);
}

std::size_t filter(unsigned flags, std::size_t cd_nelmts, const unsigned cd_values[], std::size_t nbytes,
                   std::size_t* buf_size, void** buf) {
  const char* func = (flags & H5Z_FLAG_REVERSE) ? "H5Z_normpack_decode" : "H5Z_normpack_encode";
  try {
    if (cd_nelmts < 3 || cd_values[0] != H5Z_NORMPACK_CD_VERSION)
      throw ChunkError("normpack: the dataset's cd_values are not the version-1 layout");
    if (cd_values[1] == H5Z_NORMPACK_MODE_VECTOR) return vector_filter(flags, cd_nelmts, cd_values, nbytes, buf_size, buf);
    if (cd_nelmts != H5Z_NORMPACK_CD_NELMTS || cd_values[1] != H5Z_NORMPACK_MODE_UNIT)
      throw ChunkError("normpack: the dataset's cd_values are not the version-1 unit layout (" +
                       std::to_string(cd_nelmts) + " words)");
    const std::string name = codec_name_of(cd_values[H5Z_NORMPACK_CD_BITS], cd_values[H5Z_NORMPACK_CD_METHOD],
                                           cd_values[H5Z_NORMPACK_CD_BASE]);
    const unsigned elem = cd_values[H5Z_NORMPACK_CD_ELEM_SIZE];
    const std::uint64_t vectors = cd_values[H5Z_NORMPACK_CD_CHUNK_VECTORS];
    const auto bytes = std::span(static_cast<const std::byte*>(*buf), nbytes);
    if (flags & H5Z_FLAG_REVERSE) {
      const auto info = normpack::h5::inspect_chunk(bytes);
      if (info.mode != H5Z_NORMPACK_MODE_UNIT || info.codec_name != name || info.elem_size != elem ||
          info.count != vectors)
        throw ChunkError("normpack: a chunk of " + std::to_string(info.count) + " vectors of " + info.codec_name +
                         " in a dataset of " + std::to_string(vectors) + " vectors a chunk of " + name);
      if (info.count > (std::uint64_t{1} << 32) / (3 * std::uint64_t{elem}))
        throw ChunkError("normpack: a chunk of " + std::to_string(info.count) + " vectors is over HDF5's 4 GiB chunks");
      const std::size_t size = info.count * 3 * std::size_t{elem};
      const auto codec = normpack::h5::codec_for(info.codec_name);
      const std::size_t n = hand_back(
          size, [&](std::byte* out) { normpack::h5::decode_chunk(bytes, info, *codec, std::span(out, size)); },
          buf_size, buf);
      g_chunks_decoded.fetch_add(1, std::memory_order_relaxed);
      return n;
    }
    if (elem != 4 && elem != 8) throw ChunkError("normpack: element size " + std::to_string(elem) + " (word 3)");
    if (nbytes % (3 * elem) != 0)
      throw ChunkError("normpack: a chunk of " + std::to_string(nbytes) + " bytes is not whole 3-vectors");
    const auto encoded = normpack::h5::encode_chunk(*normpack::h5::codec_for(name), *buf, nbytes / (3 * elem), elem);
    return hand_back(
        encoded.size(), [&](std::byte* out) { std::memcpy(out, encoded.data(), encoded.size()); }, buf_size, buf);
  } catch (const std::exception& ex) {
    push_error(func, H5E_CANTFILTER, ex.what());
    return 0;
  } catch (...) {
    push_error(func, H5E_CANTFILTER, "normpack filter: unexpected failure");
    return 0;
  }
}

const H5Z_class2_t kFilterClass = {
    H5Z_CLASS_T_VERS,
    H5Z_FILTER_NORMPACK,
    1,
    1,
    "normpack: unit vectors with a certified angular error (provisional id)",
    can_apply,
    set_local,
    filter,
};

herr_t set_filter(hid_t dcpl, const std::vector<unsigned>& cd) {
  if (H5Z_normpack_register() < 0) return -1;
  return H5Pset_filter(dcpl, H5Z_FILTER_NORMPACK, H5Z_FLAG_MANDATORY, cd.size(), cd.data());
}

std::vector<unsigned> request(unsigned kind) {
  std::vector<unsigned> cd(H5Z_NORMPACK_CD_NELMTS, 0);
  cd[0] = H5Z_NORMPACK_CD_VERSION;
  cd[1] = H5Z_NORMPACK_MODE_UNIT;
  cd[2] = kind;
  return cd;
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) H5PL_type_t H5PLget_plugin_type(void) { return H5PL_TYPE_FILTER; }
__attribute__((visibility("default"))) const void* H5PLget_plugin_info(void) { return &kFilterClass; }

__attribute__((visibility("default"))) int H5Z_normpack_register(void) {
  const htri_t avail = H5Zfilter_avail(H5Z_FILTER_NORMPACK);
  if (avail > 0) return 0;
  return H5Zregister(&kFilterClass) < 0 ? -1 : 0;
}

__attribute__((visibility("default"))) herr_t H5Pset_normpack_max_error(hid_t dcpl, double max_error_deg) {
  if (!(max_error_deg > 0) || !std::isfinite(max_error_deg)) {
    push_error("H5Pset_normpack_max_error", H5E_BADVALUE,
               "normpack: max_error_deg " + std::to_string(max_error_deg) + "; want a positive finite number of degrees");
    return -1;
  }
  auto cd = request(H5Z_NORMPACK_BY_MAX_ERROR);
  put_double(&cd[H5Z_NORMPACK_CD_TARGET], max_error_deg);
  return set_filter(dcpl, cd);
}

__attribute__((visibility("default"))) herr_t H5Pset_normpack_bits(hid_t dcpl, unsigned bits) {
  if (bits < normpack::kFrontierMinBits || bits > normpack::kFrontierMaxBits) {
    push_error("H5Pset_normpack_bits", H5E_BADVALUE,
               "normpack: " + std::to_string(bits) + " bits; want 8 to 32");
    return -1;
  }
  auto cd = request(H5Z_NORMPACK_BY_BITS);
  cd[H5Z_NORMPACK_CD_BITS] = bits;
  return set_filter(dcpl, cd);
}

__attribute__((visibility("default"))) herr_t H5Pset_normpack_codec(hid_t dcpl, const char* codec_name) {
  auto cd = request(H5Z_NORMPACK_BY_CODEC);
  if (H5Z_normpack_codec_numbers(codec_name, &cd[H5Z_NORMPACK_CD_METHOD], &cd[H5Z_NORMPACK_CD_BASE],
                                 &cd[H5Z_NORMPACK_CD_BITS]) < 0) {
    push_error("H5Pset_normpack_codec", H5E_BADVALUE,
               std::string("normpack: codec name '") + (codec_name ? codec_name : "(null)") +
                   "': want METHOD:BASE:BITS or METHOD:BITS with a method and base this filter knows");
    return -1;
  }
  return set_filter(dcpl, cd);
}

__attribute__((visibility("default"))) herr_t H5Pset_normpack_vectors(hid_t dcpl, double min_magnitude,
                                                                      double max_magnitude, double max_angle_deg,
                                                                      double max_rel_magnitude, double max_abs_error,
                                                                      double max_rel_error) {
  std::vector<unsigned> cd(H5Z_NORMPACK_CD_NELMTS_VECTOR - 1, 0);
  cd[0] = H5Z_NORMPACK_CD_VERSION;
  cd[1] = H5Z_NORMPACK_MODE_VECTOR;
  cd[2] = H5Z_NORMPACK_BY_VECTOR_TARGETS;
  put_double(&cd[H5Z_NORMPACK_CD_VT_LO], min_magnitude);
  put_double(&cd[H5Z_NORMPACK_CD_VT_HI], max_magnitude);
  const double targets[4] = {max_angle_deg, max_rel_magnitude, max_abs_error, max_rel_error};
  for (unsigned k = 0; k < 4; ++k) {
    if (targets[k] == 0) continue;
    if (!(targets[k] > 0) || !std::isfinite(targets[k])) {
      push_error("H5Pset_normpack_vectors", H5E_BADVALUE,
                 "normpack: vector target " + std::to_string(targets[k]) + "; want a positive finite number, or 0 for none");
      return -1;
    }
    // Stored as float32, rounded down: never a looser target than asked.
    float f = float(targets[k]);
    if (double(f) > targets[k]) f = std::nextafter(f, 0.0f);
    cd[H5Z_NORMPACK_CD_VT_WHICH] |= 1u << k;
    cd[H5Z_NORMPACK_CD_VT_VALUES + k] = std::bit_cast<unsigned>(f);
  }
  if (cd[H5Z_NORMPACK_CD_VT_WHICH] == 0) {
    push_error("H5Pset_normpack_vectors", H5E_BADVALUE, "normpack: no vector target given (all 0)");
    return -1;
  }
  return set_filter(dcpl, cd);
}

__attribute__((visibility("default"))) const char* H5Z_normpack_method_name(unsigned method) {
  return method < kMethodCount ? kMethods[method] : nullptr;
}

__attribute__((visibility("default"))) const char* H5Z_normpack_base_name(unsigned base) {
  return base < kBaseCount ? kBases[base] : nullptr;
}

__attribute__((visibility("default"))) int H5Z_normpack_codec_numbers(const char* codec_name, unsigned* method,
                                                                       unsigned* base, unsigned* bits) {
  if (codec_name == nullptr) return -1;
  const std::string name = codec_name;
  const std::size_t first = name.find(':'), last = name.rfind(':');
  if (first == std::string::npos || first == 0) return -1;
  unsigned b = 0;
  const char* p = name.data() + last + 1;
  const char* e = name.data() + name.size();
  const auto res = std::from_chars(p, e, b);
  if (p == e || res.ec != std::errc() || res.ptr != e || b < 1 || b > 32) return -1;
  const unsigned m = number_of(kMethods, name.substr(0, first));
  const unsigned s = first == last ? 0 : number_of(kBases, name.substr(first + 1, last - first - 1));
  if (m >= kMethodCount || s >= kBaseCount || (first != last && s == 0)) return -1;
  if (method) *method = m;
  if (base) *base = s;
  if (bits) *bits = b;
  return 0;
}

__attribute__((visibility("default"))) unsigned long long H5Z_normpack_chunks_decoded(void) {
  return g_chunks_decoded.load(std::memory_order_relaxed);
}

}  // extern "C"
