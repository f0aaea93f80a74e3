// normpack shader decoders: the GLSL 4.50 prelude (Vulkan, and OpenGL 4.3+).
// The decoders (the other files of this folder) are written once in a subset
// common to GLSL and OpenCL C; this prelude maps its NP_ names. The data
// words are one std430 `uint` array (docs/gpu.md has each decoder's layout).
// Set NORMPACK_SET / NORMPACK_BINDING before it to move the buffer.
#ifndef NORMPACK_SET
#define NORMPACK_SET 0
#endif
#ifndef NORMPACK_BINDING
#define NORMPACK_BINDING 0
#endif
#if NP_HAS_WORDS
#ifdef VULKAN
layout(std430, set = NORMPACK_SET, binding = NORMPACK_BINDING) readonly buffer NormpackWords {
#else
layout(std430, binding = NORMPACK_BINDING) readonly buffer NormpackWords {
#endif
  uint normpack_words[];
};
#endif
#define NP_F3 vec3
#define np_f3(x, y, z) vec3(x, y, z)
#define np_float(x) float(x)
#define np_int(x) int(x)
#define np_uint(x) uint(x)
#define np_word(i) normpack_words[i]
#define np_word_float(i) uintBitsToFloat(normpack_words[i])
#define np_rsqrt(x) inversesqrt(x)
// No contraction into FMA: the sums round as the CPU decode's do.
#define NP_PRECISE precise
#define NP_DATA_PARAM
#define NP_DATA_ARG
