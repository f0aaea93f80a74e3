// The list of methods make_codec knows. One entry a method; each method's
// factory lives in its own file under src/codecs/.
#include <stdexcept>

#include "codecs/factories.hpp"
#include "normpack/codec.hpp"

namespace normpack {
namespace {

struct Registered {
  MethodInfo info;
  std::unique_ptr<Codec> (*make)(const CodecSpec&);
};

const std::vector<Registered>& registry() {
  static const std::vector<Registered> r{
      {{"subdivision", true, "Griffith et al. 2007: recursive 4-to-1 subdivision, a table of all vertices"},
       make_subdivision_codec},
      {{"barycentric", true, "Griffith et al. 2007: fixed-precision barycentric coordinates in a base face"},
       make_barycentric_codec},
      {{"dense-barycentric", true, "barycentric lattice of any frequency d, every lattice point one code, table-free"},
       make_dense_barycentric_codec},
      {{"geodesic", true, "geodesic refinement of any frequency d, a table of its points, nearest-code encoding"},
       make_geodesic_codec},
      {{"table", true, "a stored table optimised for the bound (lattice-115 at 16 bits), nearest-code encoding"},
       make_table_codec},
      {{"bifs", false, "MPEG-4 BIFS / QSplat: cube faces, atan-warped coordinates"}, make_bifs_codec},
      {{"healpix", false, "Gorski et al. 2005: HEALPix pixel centres (healpix_cxx) plus the two poles"},
       make_healpix_codec},
      {{"cube", false, "Ahn et al. 2006: regular grid on the cube faces"}, make_cube_codec},
      {{"spherical", false, "fixed-precision spherical coordinates (theta, phi)"}, make_spherical_codec},
      {{"deering", false, "Deering 1995: warped spherical coordinates in the 48 octant-sextant triangles"},
       make_deering_codec},
      {{"octahedron", false, "Botsch et al. 2002: subdivided octahedron, face normals as representatives"},
       make_octahedron_codec},
      {{"3dmc", false, "MPEG-4 3DMC (Taubin et al. 1998): octant + planar subdivided octahedron face"},
       make_tdmc_codec},
      {{"pnorms", true, "Oliveira & Buxton 2006: all levels of a subdivided Platonic solid (default icosahedron)"},
       make_pnorms_codec},
      {{"projection", false, "Isenburg & Snoeyink 2002: largest axis + the two smallest components"},
       make_projection_codec},
      {{"octahedral", false, "octahedral map, plain rounding (meshoptimizer meshopt_encodeFilterOct, Draco)"},
       make_octahedral_codec},
      {{"octahedral-precise", false, "Cigolle et al. 2014: octahedral map, best of the four neighbouring roundings"},
       make_octahedral_precise_codec},
      {{"fibonacci", false, "Keinert et al. 2015: spherical Fibonacci points, inverse mapping"}, make_fibonacci_codec},
  };
  return r;
}

}  // namespace

const std::vector<MethodInfo>& codec_methods() {
  static const std::vector<MethodInfo> infos = [] {
    std::vector<MethodInfo> v;
    for (const auto& r : registry()) v.push_back(r.info);
    return v;
  }();
  return infos;
}

std::unique_ptr<Codec> make_codec(const CodecSpec& spec) {
  for (const auto& r : registry())
    if (r.info.name == spec.method) {
      if (!r.info.takes_base && !spec.base.empty())
        throw std::invalid_argument("method '" + spec.method + "' takes no base polyhedron (got '" + spec.base + "')");
      return r.make(spec);
    }
  std::string known;
  for (const auto& r : registry()) known += (known.empty() ? "" : ", ") + r.info.name;
  throw std::invalid_argument("unknown method '" + spec.method + "'; known: " + known);
}

}  // namespace normpack
