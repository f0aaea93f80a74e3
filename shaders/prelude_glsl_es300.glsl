// normpack shader decoders: the GLSL ES 3.00 prelude (WebGL 2, OpenGL ES 3.0).
// ES 3.00 has no storage buffers: the data words are the texels of a
// `usampler2D` (format R32UI, NORMPACK_TEXTURE_WIDTH texels a row, word i at
// (i % width, i / width)), bound to the uniform `normpack_words`.
precision highp float;
precision highp int;
#if NP_HAS_WORDS
precision highp usampler2D;
uniform highp usampler2D normpack_words;
#define np_word(i) (texelFetch(normpack_words, ivec2(int((i) % NORMPACK_TEXTURE_WIDTH), int((i) / NORMPACK_TEXTURE_WIDTH)), 0).r)
#define np_word_float(i) uintBitsToFloat(np_word(i))
#endif
#define NP_F3 vec3
#define np_f3(x, y, z) vec3(x, y, z)
#define np_float(x) float(x)
#define np_int(x) int(x)
#define np_uint(x) uint(x)
#define np_rsqrt(x) inversesqrt(x)
// ES 3.00 has no `precise`: contraction may fuse; docs/gpu.md bounds it.
#define NP_PRECISE
#define NP_DATA_PARAM
#define NP_DATA_ARG
