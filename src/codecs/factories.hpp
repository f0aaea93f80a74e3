// Factories of the codec methods, for the registry (src/codecs/codec_registry.cpp).
// Each throws std::invalid_argument naming what is wrong with the spec.
#pragma once

#include <memory>

#include "core/codec_core.hpp"

namespace normpack {

std::unique_ptr<Codec> make_subdivision_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_barycentric_codec(const CodecSpec& spec);
// normpack's own: every lattice point one code (any d), and its table twin.
std::unique_ptr<Codec> make_dense_barycentric_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_geodesic_codec(const CodecSpec& spec);
// A stored table optimised offline for the bound (src/codecs/own/table_codec.cpp),
// and the direction of one of its stored words (two 24-bit octahedral
// coordinates, docs/codes.md).
std::unique_ptr<Codec> make_table_codec(const CodecSpec& spec);
Vec3 table_direction(std::uint64_t word);

// The comparison methods of the paper's Table 3 and today's table-free codecs.
std::unique_ptr<Codec> make_bifs_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_healpix_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_cube_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_spherical_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_deering_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_octahedron_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_tdmc_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_pnorms_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_projection_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_octahedral_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_octahedral_precise_codec(const CodecSpec& spec);
std::unique_ptr<Codec> make_fibonacci_codec(const CodecSpec& spec);

}  // namespace normpack
