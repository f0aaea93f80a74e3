/* The normpack HDF5 filter: datasets of 3-vectors, unit normals (directions)
 * or, in vector mode, vectors with a length, compressed with certified
 * bounds (the angle, in degrees, and in vector mode the magnitude and the
 * vector's error), every chunk decoding alone.
 *
 * Readers need nothing but the plugin (libh5z_normpack.so) on
 * HDF5_PLUGIN_PATH; writers use the H5Pset_normpack_* calls below, or
 * H5Pset_filter with the cd_values laid out below (h5repack -f UD=...).
 * Usage, the stored parameters and the chunk layout: docs/hdf5.md.
 *
 * Datasets the filter accepts (its can_apply; anything else fails with an
 * HDF5 error saying why): float32 or float64 in native (little-endian) byte
 * order, whose chunks hold whole 3-vectors: the fastest-varying chunk
 * dimension is 3, or the element type is an array[3] of those floats.
 *
 * Unit mode: every value read back is within the dataset's certified bound
 * (cd_values words 8 and 9, degrees: the codec's error_bound() +
 * float_allowance()) of the direction written. Only directions are kept: a
 * vector of length 2 reads back of length 1. Vectors without a direction
 * (zero, NaN, infinite) are kept bit for bit. Vector mode: below.
 *
 * A chunk that is corrupt or truncated fails the read with an HDF5 error; it
 * never yields data.
 *
 * Cost: O(n) a chunk to encode or decode; a codec (and its table, for table
 * codecs) is built on first use per process.
 *
 * Thread safety: as HDF5's (the filter keeps one codec per name for the
 * process, built once under a lock). */
#ifndef NORMPACK_H5Z_NORMPACK_H
#define NORMPACK_H5Z_NORMPACK_H

#include <hdf5.h>

/* PROVISIONAL: an id from the range 256-511 that HDF5 sets aside for testing.
 * Files written with it are readable by this plugin only while no other
 * filter of the reader's HDF5 uses 421 (some ids of the range, 305 LZO and 307
 * BZIP2 among them, were registered before it was set aside; 421 is not one of
 * those listed). A permanent id (32000 and up) is
 * assigned by The HDF Group on request (help@hdfgroup.org, with the filter's
 * name, a contact, a short description and where its source and docs are);
 * it is then listed in their registered-filters page. When it is assigned,
 * this define changes and the plugin can register under both, to keep reading the files of 421. */
#define H5Z_FILTER_NORMPACK 421

/* cd_values: 12 unsigned int words, in every file the same layout (h5py
 * reads at most 16). The writer gives words 0-2 and those its request kind
 * names (shorter lists are padded with 0); set_local fills in the rest, so
 * that the file says by itself how it was coded. A double is two words, its
 * low 32 bits first (the order of a little-endian double's bytes). Methods
 * and bases are stored by number: the tables H5Z_normpack_method_name and
 * H5Z_normpack_base_name (docs/hdf5.md lists them), which only ever grow. */
#define H5Z_NORMPACK_CD_VERSION 1u     /* word 0: the layout of these words */
#define H5Z_NORMPACK_MODE_UNIT 0u      /* word 1: unit normals (directions) */
#define H5Z_NORMPACK_MODE_VECTOR 1u    /* word 1: vectors with length (float32; layout below) */
#define H5Z_NORMPACK_BY_MAX_ERROR 0u   /* word 2: words 10,11 a target error, degrees (double) */
#define H5Z_NORMPACK_BY_BITS 1u        /* word 2: word 5 a number of bits (8..32) */
#define H5Z_NORMPACK_BY_CODEC 2u       /* word 2: words 5,6,7 bits, method and base numbers */
#define H5Z_NORMPACK_CD_ELEM_SIZE 3     /* set_local: 4 (float32) or 8 (float64) */
#define H5Z_NORMPACK_CD_CHUNK_VECTORS 4 /* set_local: vectors in one chunk */
#define H5Z_NORMPACK_CD_BITS 5          /* bits per code */
#define H5Z_NORMPACK_CD_METHOD 6        /* method number, from 1 (H5Z_normpack_method_name) */
#define H5Z_NORMPACK_CD_BASE 7          /* base polyhedron number; 0 for a method without one */
#define H5Z_NORMPACK_CD_BOUND 8         /* words 8,9: the certified bound, degrees, float rounding included */
#define H5Z_NORMPACK_CD_TARGET 10       /* words 10,11: the target asked for, degrees (0: asked by bits or codec) */
#define H5Z_NORMPACK_CD_NELMTS 12

/* Vector mode (word 1 = 1): a direction codec and a magnitude quantizer
 * (normpack/vector_codec.hpp), float32 datasets only, 15 words stored.
 * Words 0-4 as above. The writer asks by targets (word 2 = 3):
 *   words 6,7 and 8,9: the declared magnitude range lo, hi (doubles);
 *   word 5: which targets are set, bit 0 the largest angle (degrees), bit 1
 *   the relative magnitude error, bit 2 the absolute error |v - v'|, bit 3
 *   the relative error |v - v'| / |v|; words 10-13 their values, float32
 *   bits, in that order.
 * set_local resolves them (fewest_bits_for_vectors, direction codecs without
 * a table) to the codec's spec, word 2 = 4, which a writer may also give:
 *   words 5,6,7: direction bits, method and base numbers (as above);
 *   word 8: the scale (1 logarithmic, 2 linear) | magnitude bits << 8;
 *   words 9,10 lo, 11,12 hi, 13,14 the bins' step (doubles; 0: derived).
 * Vectors coded 0 that are not all zero bytes (NaN, infinite, a magnitude
 * outside the range, a signed zero) are kept bit for bit. */
#define H5Z_NORMPACK_BY_VECTOR_TARGETS 3u
#define H5Z_NORMPACK_BY_VECTOR_SPEC 4u
#define H5Z_NORMPACK_CD_VT_WHICH 5
#define H5Z_NORMPACK_CD_VT_LO 6
#define H5Z_NORMPACK_CD_VT_HI 8
#define H5Z_NORMPACK_CD_VT_VALUES 10
#define H5Z_NORMPACK_CD_VSCALE 8
#define H5Z_NORMPACK_CD_VLO 9
#define H5Z_NORMPACK_CD_VHI 11
#define H5Z_NORMPACK_CD_VSTEP 13
#define H5Z_NORMPACK_CD_NELMTS_VECTOR 15

#ifdef __cplusplus
extern "C" {
#endif

/* Registers the filter with the HDF5 library the program runs with, for a
 * program that links the plugin rather than loading it from
 * HDF5_PLUGIN_PATH. Idempotent. Returns a negative value on failure. */
int H5Z_normpack_register(void);

/* Adds the filter to a dataset creation property list (registering it first
 * where needed). Returns a negative value on failure, with an HDF5 error
 * pushed; the codec is resolved when the dataset is created (set_local),
 * which fails for a target no codec of up to 32 bits reaches.
 * - max_error: the fewest bits whose certified bound plus float rounding is
 *   at most max_error_deg degrees, among the codecs needing no table;
 * - bits: the codec with the smallest certified bound at that many bits
 *   (8..32), needing no table;
 * - codec: a codec by name, METHOD:BASE:BITS or METHOD:BITS (`normpack
 *   methods`); table codecs build their table on first use. */
herr_t H5Pset_normpack_max_error(hid_t dcpl, double max_error_deg);
herr_t H5Pset_normpack_bits(hid_t dcpl, unsigned bits);
herr_t H5Pset_normpack_codec(hid_t dcpl, const char* codec_name);

/* Vector mode: every float32 vector whose magnitude is in [min_magnitude,
 * max_magnitude] reads back within each target given (0: not given; at
 * least one): the largest angle in degrees, the relative magnitude error,
 * the absolute error |v - v'|, the relative error |v - v'| / |v| (a relative
 * target needs min_magnitude > 0). Fewest bits; fails at dataset creation
 * when no codec (up to 32 direction and 20 magnitude bits) meets them. */
herr_t H5Pset_normpack_vectors(hid_t dcpl, double min_magnitude, double max_magnitude, double max_angle_deg,
                               double max_rel_magnitude, double max_abs_error, double max_rel_error);

/* The names behind method and base numbers (NULL for a number not in the
 * table; base 0 is "", no base), and the numbers and bits of a codec name
 * (METHOD:BASE:BITS or METHOD:BITS); returns a negative value for a name
 * with a method or base not in the tables, or malformed. O(1); thread-safe. */
const char* H5Z_normpack_method_name(unsigned method);
const char* H5Z_normpack_base_name(unsigned base);
int H5Z_normpack_codec_numbers(const char* codec_name, unsigned* method, unsigned* base, unsigned* bits);

/* How many chunks this process has decoded through the filter: reads of a
 * hyperslab decode only the chunks they touch. Thread-safe. */
unsigned long long H5Z_normpack_chunks_decoded(void);

#ifdef __cplusplus
}
#endif

#endif /* NORMPACK_H5Z_NORMPACK_H */
