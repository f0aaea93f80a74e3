/* The paper's use case through HDF5, in C: a time-dependent normal field,
 * T steps of N unit normals, written once through the normpack filter in
 * chunks of one step and C vectors; then read as a viewer would, one whole
 * time step, and one spatial subset across all steps. Checks every value
 * read against the certified bound the file stores, and exits 1 if one
 * errs by more.
 *
 *   example_hdf5_time_series [FILE [T [N [C [MAX_ERROR_DEG]]]]]
 *
 * A reader needs nothing of normpack but the plugin on HDF5_PLUGIN_PATH;
 * this program links it and registers it itself (H5Pset_normpack_*). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <hdf5.h>
#include <normpack/h5z_normpack.h>

/* Step t's normal i: a sphere's normals, turning and rippling in time, along
 * a spiral whose consecutive points are neighbours (as a mesh's vertex order
 * mostly keeps them). */
static void field(unsigned t, unsigned i, unsigned n, float out[3]) {
  const double z = 1.0 - 2.0 * (i + 0.5) / n, r = sqrt(1.0 - z * z);
  const double phi = 1.8 * sqrt((double)n) * acos(z) + 0.05 * t;
  double x = r * cos(phi), y = r * sin(phi), w = z + 0.1 * sin(0.3 * t + 4 * x);
  const double len = sqrt(x * x + y * y + w * w);
  out[0] = (float)(x / len), out[1] = (float)(y / len), out[2] = (float)(w / len);
}

static double angle_deg(const float a[3], const float b[3]) {
  const double cx = (double)a[1] * b[2] - (double)a[2] * b[1], cy = (double)a[2] * b[0] - (double)a[0] * b[2],
               cz = (double)a[0] * b[1] - (double)a[1] * b[0];
  const double dot = (double)a[0] * b[0] + (double)a[1] * b[1] + (double)a[2] * b[2];
  return atan2(sqrt(cx * cx + cy * cy + cz * cz), dot) * 180.0 / 3.14159265358979323846;
}

static int fail(const char* what) {
  fprintf(stderr, "Error: %s\n", what);
  H5Eprint2(H5E_DEFAULT, stderr);
  return 1;
}

int main(int argc, char** argv) {
  const char* path = argc > 1 ? argv[1] : "normals_time_series.h5";
  const unsigned T = argc > 2 ? (unsigned)atoi(argv[2]) : 16, N = argc > 3 ? (unsigned)atoi(argv[3]) : 20000,
                 C = argc > 4 ? (unsigned)atoi(argv[4]) : 4096;
  const double max_error = argc > 5 ? atof(argv[5]) : 0.1;
  if (T == 0 || N == 0 || C == 0 || C > N || !(max_error > 0)) {
    fprintf(stderr, "usage: %s [FILE [T [N [C [MAX_ERROR_DEG]]]]], 1 <= C <= N\n", argv[0]);
    return 1;
  }
  float* data = malloc(sizeof(float) * 3 * (size_t)T * N);
  if (!data) return fail("out of memory");
  for (unsigned t = 0; t < T; ++t)
    for (unsigned i = 0; i < N; ++i) field(t, i, N, &data[3 * ((size_t)t * N + i)]);

  /* Write: chunks of one step and C vectors. */
  const hsize_t dims[3] = {T, N, 3}, chunk[3] = {1, C, 3};
  hid_t file = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  hid_t space = H5Screate_simple(3, dims, NULL);
  if (file < 0 || H5Pset_chunk(dcpl, 3, chunk) < 0 || H5Pset_normpack_max_error(dcpl, max_error) < 0)
    return fail("cannot set up the file");
  hid_t dset = H5Dcreate2(file, "normals", H5T_NATIVE_FLOAT, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  if (dset < 0 || H5Dwrite(dset, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    return fail("cannot write the dataset");
  const hsize_t stored = H5Dget_storage_size(dset);
  H5Dclose(dset);
  H5Sclose(space);
  H5Pclose(dcpl);
  H5Fclose(file);

  /* Read as a viewer does, with the chunk cache off so that each read
   * decodes what it touches. The file says how it was coded. */
  file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  hid_t dapl = H5Pcreate(H5P_DATASET_ACCESS);
  H5Pset_chunk_cache(dapl, 0, 0, 1.0);
  dset = H5Dopen2(file, "normals", dapl);
  if (dset < 0) return fail("cannot open the dataset");
  dcpl = H5Dget_create_plist(dset);
  unsigned cd[H5Z_NORMPACK_CD_NELMTS], flags = 0, config = 0;
  size_t ncd = H5Z_NORMPACK_CD_NELMTS;
  if (H5Pget_filter_by_id2(dcpl, H5Z_FILTER_NORMPACK, &flags, &ncd, cd, 0, NULL, &config) < 0)
    return fail("the dataset has no normpack filter");
  H5Pclose(dcpl);
  const uint64_t bound_bits = (uint64_t)cd[H5Z_NORMPACK_CD_BOUND] | (uint64_t)cd[H5Z_NORMPACK_CD_BOUND + 1] << 32;
  double bound;
  memcpy(&bound, &bound_bits, sizeof bound);
  const char* method = H5Z_normpack_method_name(cd[H5Z_NORMPACK_CD_METHOD]);
  const char* base = H5Z_normpack_base_name(cd[H5Z_NORMPACK_CD_BASE]);
  char codec[128];
  snprintf(codec, sizeof codec, "%s%s%s:%u", method ? method : "?", base && *base ? ":" : "", base ? base : "",
           cd[H5Z_NORMPACK_CD_BITS]);

  hid_t fspace = H5Dget_space(dset);
  double worst = 0;
  /* One time step, the middle one. */
  const unsigned t0 = T / 2;
  float* step = malloc(sizeof(float) * 3 * N);
  const hsize_t s_start[3] = {t0, 0, 0}, s_count[3] = {1, N, 3};
  hid_t mspace = H5Screate_simple(3, s_count, NULL);
  unsigned long long before = H5Z_normpack_chunks_decoded();
  H5Sselect_hyperslab(fspace, H5S_SELECT_SET, s_start, NULL, s_count, NULL);
  if (!step || H5Dread(dset, H5T_NATIVE_FLOAT, mspace, fspace, H5P_DEFAULT, step) < 0)
    return fail("cannot read a time step");
  const unsigned long long step_chunks = H5Z_normpack_chunks_decoded() - before;
  H5Sclose(mspace);
  for (unsigned i = 0; i < N; ++i) {
    const double a = angle_deg(&data[3 * ((size_t)t0 * N + i)], &step[3 * (size_t)i]);
    worst = a > worst ? a : worst;
  }
  /* A spatial subset (a 100-vector region) across every step. */
  const unsigned k = N < 100 ? N : 100, i0 = (N - k) / 3;
  float* subset = malloc(sizeof(float) * 3 * (size_t)T * k);
  const hsize_t r_start[3] = {0, i0, 0}, r_count[3] = {T, k, 3};
  mspace = H5Screate_simple(3, r_count, NULL);
  before = H5Z_normpack_chunks_decoded();
  H5Sselect_hyperslab(fspace, H5S_SELECT_SET, r_start, NULL, r_count, NULL);
  if (!subset || H5Dread(dset, H5T_NATIVE_FLOAT, mspace, fspace, H5P_DEFAULT, subset) < 0)
    return fail("cannot read a subset");
  const unsigned long long subset_chunks = H5Z_normpack_chunks_decoded() - before;
  H5Sclose(mspace);
  for (unsigned t = 0; t < T; ++t)
    for (unsigned i = 0; i < k; ++i) {
      const double a = angle_deg(&data[3 * ((size_t)t * N + i0 + i)], &subset[3 * ((size_t)t * k + i)]);
      worst = a > worst ? a : worst;
    }
  H5Sclose(fspace);
  H5Dclose(dset);
  H5Pclose(dapl);
  H5Fclose(file);

  const double raw = 12.0 * T * N;
  printf("%s: %u steps x %u normals, chunks of 1 x %u, codec %s (%u bits)\n", path, T, N, C, codec,
         cd[H5Z_NORMPACK_CD_BITS]);
  printf("stored %llu bytes of %.0f (%.2f%%), certified bound %.6f deg (asked %.4f)\n", (unsigned long long)stored,
         raw, 100.0 * stored / raw, bound, max_error);
  printf("one time step: %llu chunks decoded; vectors %u..%u of every step: %llu chunks decoded\n", step_chunks, i0,
         i0 + k - 1, subset_chunks);
  printf("largest angle read back: %.6f deg\n", worst);
  free(data);
  free(step);
  free(subset);
  if (!(worst <= bound) || !(bound <= max_error)) {
    fprintf(stderr, "Error: an angle of %.6f deg beyond the certified %.6f\n", worst, bound);
    return 1;
  }
  const unsigned long long per_step = (N + C - 1) / C;
  if (step_chunks != per_step) {
    fprintf(stderr, "Error: a time step decoded %llu chunks, not %llu\n", step_chunks, per_step);
    return 1;
  }
  return 0;
}
