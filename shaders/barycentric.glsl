// The barycentric decode (method barycentric, Griffith et al. section 4.3;
// docs/codes.md). Defines (normpack::gpu sets them):
//   NP_BARY_C      bits a weight, c (uint)
//   NP_BARY_MASK   (1u << c) - 1u, also d
//   NP_BARY_FACES  the base's face count F (uint)
// Words: face f's corners sorted by vertex index, v0 v1 v2, as 9 floats
// (x y z each) from word 9 f. The lattice sum is the CPU's float decode,
// operation for operation (lattice.glsl, which this decode needs first).
NP_F3 normpack_decode(uint code NP_DATA_PARAM) {
  uint face = code >> (2u * NP_BARY_C);
  uint i = (code >> NP_BARY_C) & NP_BARY_MASK;
  uint j = code & NP_BARY_MASK;
  if (face >= NP_BARY_FACES || i + j > NP_BARY_MASK) return np_f3(0.0f, 0.0f, 0.0f);
  uint k = NP_BARY_MASK - i - j;
  uint base = 9u * face;
  return np_lattice_point(np_float(i), np_float(j), np_float(k), base, base + 3u, base + 6u NP_DATA_ARG);
}
