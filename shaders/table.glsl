// The stored-table decode (methods subdivision, table and geodesic: the code
// is an index into a table of directions; docs/codes.md). Defines
// (normpack::gpu sets them):
//   NP_TABLE_COUNT  the number of valid codes, 0 .. count - 1 (uint)
// Words: direction c as 3 floats (x y z) from word 3 c, the CPU decode's
// float32 bits, so the shader decode is the CPU's bit for bit.
NP_F3 normpack_decode(uint code NP_DATA_PARAM) {
  if (code >= NP_TABLE_COUNT) return np_f3(0.0f, 0.0f, 0.0f);
  uint w = 3u * code;
  return np_f3(np_word_float(w), np_word_float(w + 1u), np_word_float(w + 2u));
}
