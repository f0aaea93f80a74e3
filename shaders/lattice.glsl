// The lattice point of the barycentric and dense-barycentric decodes:
// (w0 v0 + w1 v1) + w2 v2 per component, normalised, the corners read as
// floats from words c0, c1, c2 (x y z each). The CPU's float decode operation
// for operation (src/kernels/lattice_decode.hpp, float_lattice_point): the
// sums are `precise` where the language has it, so that they round as the
// CPU's; the reciprocal square root may differ, but only as a common scale
// (docs/gpu.md derives the allowance).
NP_F3 np_lattice_point(float w0, float w1, float w2, uint c0, uint c1, uint c2 NP_DATA_PARAM) {
  NP_PRECISE NP_F3 s = np_f3(
      (w0 * np_word_float(c0) + w1 * np_word_float(c1)) + w2 * np_word_float(c2),
      (w0 * np_word_float(c0 + 1u) + w1 * np_word_float(c1 + 1u)) + w2 * np_word_float(c2 + 1u),
      (w0 * np_word_float(c0 + 2u) + w1 * np_word_float(c1 + 2u)) + w2 * np_word_float(c2 + 2u));
  NP_PRECISE float q = (s.x * s.x + s.y * s.y) + s.z * s.z;
  float r = np_rsqrt(q);
  return np_f3(s.x * r, s.y * r, s.z * r);
}
