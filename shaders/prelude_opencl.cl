// normpack shader decoders: the OpenCL C 1.2 prelude. The data words are a
// `__global const uint*` passed to normpack_decode as its second argument.
// No contraction into FMA: the sums round as the CPU decode's do (built with
// -cl-fp32-correctly-rounded-divide-sqrt, the decode is the CPU's bit for bit:
// docs/gpu.md).
#pragma OPENCL FP_CONTRACT OFF
#define NP_F3 float3
#define np_f3(x, y, z) ((float3)((x), (y), (z)))
#define np_float(x) ((float)(x))
#define np_int(x) ((int)(x))
#define np_uint(x) ((uint)(x))
#define np_word(i) normpack_words[i]
#define np_word_float(i) as_float(normpack_words[i])
#define np_rsqrt(x) (1.0f / sqrt(x))
#define NP_PRECISE
#define NP_DATA_PARAM , __global const uint* normpack_words
#define NP_DATA_ARG , normpack_words
