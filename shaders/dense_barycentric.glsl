// The dense-barycentric decode (docs/codes.md, "Dense barycentric codes").
// Defines (normpack::gpu sets them):
//   NP_DENSE_D          the frequency d (uint)
//   NP_DENSE_VERTICES   V0 = F/2 + 2 (uint)
//   NP_DENSE_EDGES      E = 3F/2 (uint)
//   NP_DENSE_INTERIOR   T = (d-1)(d-2)/2, interior points a face (uint)
//   NP_DENSE_LAST       the largest valid code, F d^2/2 + 1 (uint)
//   NP_DENSE_EDGE_WORDS, NP_DENSE_FACE_WORDS  where the edge and face lists start
//   NP_DENSE_HAS_EDGES (d > 1), NP_DENSE_HAS_INTERIOR (d > 2): 1 or 0
// Words: the base vertices as 3 floats each from word 0; edge e's vertex
// indices p < q from NP_DENSE_EDGE_WORDS + 2 e; face f's indices a0 < a1 < a2
// from NP_DENSE_FACE_WORDS + 3 f. The integers are decoded exactly (32-bit
// arithmetic, no product reaching 2^32); the lattice sum is the CPU's float
// decode, operation for operation (lattice.glsl, which this decode needs first).
NP_F3 normpack_decode(uint code NP_DATA_PARAM) {
  if (code > NP_DENSE_LAST) return np_f3(0.0f, 0.0f, 0.0f);
  if (code < NP_DENSE_VERTICES) {
    uint v = 3u * code;
    return np_lattice_point(np_float(NP_DENSE_D), 0.0f, 0.0f, v, v, v NP_DATA_ARG);
  }
  uint r = code - NP_DENSE_VERTICES;
#if NP_DENSE_HAS_EDGES
  if (r < NP_DENSE_EDGES * (NP_DENSE_D - 1u)) {
    uint e = r / (NP_DENSE_D - 1u);
    uint t = r - e * (NP_DENSE_D - 1u) + 1u;
    uint p = 3u * np_word(NP_DENSE_EDGE_WORDS + 2u * e);
    uint q = 3u * np_word(NP_DENSE_EDGE_WORDS + 2u * e + 1u);
    return np_lattice_point(np_float(NP_DENSE_D - t), np_float(t), 0.0f, p, q, q NP_DATA_ARG);
  }
  r -= NP_DENSE_EDGES * (NP_DENSE_D - 1u);
#endif
#if NP_DENSE_HAS_INTERIOR
  uint f = r / NP_DENSE_INTERIOR;
  uint s = r - f * NP_DENSE_INTERIOR;
  // n: the largest with n (n + 1) / 2 <= s. The float root is within one of
  // it (8 s + 1 is formed in float: s reaches 2^30 on the tetrahedron at 32
  // bits, past 2^32 / 8), the integer steps make it exact (n (n + 1) < 2^32).
  uint n = np_uint(floor((sqrt(8.0f * np_float(s) + 1.0f) - 1.0f) * 0.5f));
  while (n > 0u && n * (n + 1u) / 2u > s) n -= 1u;
  while ((n + 1u) * (n + 2u) / 2u <= s) n += 1u;
  uint k = s - n * (n + 1u) / 2u + 1u;
  uint j = n - k + 2u;
  uint i = NP_DENSE_D - j - k;
  uint a = NP_DENSE_FACE_WORDS + 3u * f;
  return np_lattice_point(np_float(i), np_float(j), np_float(k), 3u * np_word(a), 3u * np_word(a + 1u),
                        3u * np_word(a + 2u) NP_DATA_ARG);
#else
  return np_f3(0.0f, 0.0f, 0.0f);
#endif
}
