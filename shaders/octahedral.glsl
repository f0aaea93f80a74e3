// The octahedral decode (methods octahedral and octahedral-precise: one code
// set, docs/codes.md). Defines (normpack::gpu sets them):
//   NP_OCT_K     bits a component, 2u to 16u
//   NP_OCT_MASK  (1u << NP_OCT_K) - 1u
//   NP_OCT_S     int(2^(K-1) - 1), the grid's scale
//   NP_OCT_FULL  1 when 2K is 32 (no unused top bits), else 0
// The fold is exact in integers; the sum of squares too (at most s^2 < 2^30),
// so only the normalisation rounds: one reciprocal square root, its error a
// common scale, and one product a component (docs/gpu.md, the allowance).
int np_oct_field(uint f) {
  return ((f >> (NP_OCT_K - 1u)) != 0u) ? np_int(f) - np_int(NP_OCT_MASK) - 1 : np_int(f);
}

NP_F3 normpack_decode(uint code NP_DATA_PARAM) {
#if !NP_OCT_FULL
  if ((code >> (2u * NP_OCT_K)) != 0u) return np_f3(0.0f, 0.0f, 0.0f);
#endif
  int x = np_oct_field(code & NP_OCT_MASK);
  int y = np_oct_field((code >> NP_OCT_K) & NP_OCT_MASK);
  if (x < -NP_OCT_S || y < -NP_OCT_S) return np_f3(0.0f, 0.0f, 0.0f);
  int z = NP_OCT_S - (x < 0 ? -x : x) - (y < 0 ? -y : y);
  if (z < 0) {
    x = x >= 0 ? x + z : x - z;
    y = y >= 0 ? y + z : y - z;
  }
  int squares = x * x + y * y + z * z;
  float r = np_rsqrt(np_float(squares));
  return np_f3(np_float(x) * r, np_float(y) * r, np_float(z) * r);
}
