// The HDF5 filter through HDF5's C API (the plugin linked and registered, as
// a writer that links it does), and through HDF5's own tools (h5dump,
// h5repack) loading it from HDF5_PLUGIN_PATH.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "chunk_codec.hpp"
#include "normpack/h5z_normpack.h"
#include "normpack/codec.hpp"
#include "normpack/frontier.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/vector_codec.hpp"

namespace {

namespace fs = std::filesystem;

struct Stack {
  std::string text;
};
herr_t collect(unsigned, const H5E_error2_t* e, void* data) {
  auto* s = static_cast<Stack*>(data);
  s->text += std::string(e->desc ? e->desc : "") + "\n";
  return 0;
}
// HDF5's error stack of the last failure, one description a line.
std::string error_text() {
  Stack s;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect, &s);
  H5Eclear2(H5E_DEFAULT);
  return s.text;
}

fs::path temp_path(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("normpack-h5-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::vector<float> random_normals(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::vector<float> v(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    double x = g(rng), y = g(rng), z = g(rng);
    const double l = std::sqrt(x * x + y * y + z * z);
    v[3 * i] = float(x / l), v[3 * i + 1] = float(y / l), v[3 * i + 2] = float(z / l);
  }
  return v;
}

template <class T>
double max_angle_deg(const std::vector<T>& a, const std::vector<T>& b) {
  double worst = 0;
  for (std::size_t i = 0; i + 2 < a.size(); i += 3) {
    const double ax = a[i], ay = a[i + 1], az = a[i + 2], bx = b[i], by = b[i + 1], bz = b[i + 2];
    const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
    const double ang = std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz);
    worst = std::max(worst, ang * 180.0 / M_PI);
  }
  return worst;
}

double word_double(const unsigned* w) {
  const std::uint64_t b = std::uint64_t{w[0]} | std::uint64_t{w[1]} << 32;
  double d;
  std::memcpy(&d, &b, 8);
  return d;
}

// The dataset's stored filter parameters.
std::vector<unsigned> stored_cd(hid_t dset) {
  const hid_t dcpl = H5Dget_create_plist(dset);
  unsigned flags = 0, config = 0;
  std::size_t n = 16;
  std::vector<unsigned> cd(n);
  char name[128];
  EXPECT_GE(H5Pget_filter_by_id2(dcpl, H5Z_FILTER_NORMPACK, &flags, &n, cd.data(), sizeof name, name, &config), 0);
  H5Pclose(dcpl);
  cd.resize(n);
  return cd;
}

std::string cd_name(const std::vector<unsigned>& cd) {
  const char* method = H5Z_normpack_method_name(cd.at(H5Z_NORMPACK_CD_METHOD));
  const char* base = H5Z_normpack_base_name(cd.at(H5Z_NORMPACK_CD_BASE));
  if (!method || !base) return "?";
  return std::string(method) + (*base ? std::string(":") + base : "") + ":" + std::to_string(cd.at(H5Z_NORMPACK_CD_BITS));
}

class Hdf5Filter : public ::testing::Test {
 protected:
  void SetUp() override {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    ASSERT_GE(H5Z_normpack_register(), 0);
  }
};

// Writes data (T x N x 3 of float or double) chunked (1, chunk_n, 3) with a
// dcpl the caller configured; returns false and leaves the error stack when
// HDF5 refuses.
template <class T>
bool write_file(const fs::path& path, const std::vector<T>& data, hsize_t steps, hsize_t n, hsize_t chunk_n,
                hid_t dcpl, hid_t type) {
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t dims[3] = {steps, n, 3}, chunk[3] = {1, chunk_n, 3};
  H5Pset_chunk(dcpl, 3, chunk);
  const hid_t space = H5Screate_simple(3, dims, nullptr);
  const hid_t d = H5Dcreate2(f, "normals", type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  bool ok = d >= 0;
  if (ok) ok = H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) >= 0;
  if (d >= 0) H5Dclose(d);
  H5Sclose(space);
  H5Fclose(f);
  return ok;
}

template <class T>
std::vector<T> read_all(const fs::path& path, hid_t type, std::size_t count, std::string* error = nullptr) {
  std::vector<T> back(count);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, "normals", H5P_DEFAULT);
  // Every HDF5 call clears the error stack: read it before closing.
  const herr_t r = H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, back.data());
  const std::string text = r < 0 ? error_text() : "";
  if (error) *error = r < 0 ? text : "read";
  else EXPECT_GE(r, 0) << text;
  H5Dclose(d);
  H5Fclose(f);
  return back;
}

TEST_F(Hdf5Filter, Float32RoundTripWithinTheCertifiedBound) {
  const hsize_t steps = 3, n = 2000;
  const auto data = random_normals(steps * n, 1);
  const auto path = temp_path("f32.h5");
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  ASSERT_GE(H5Pset_normpack_max_error(dcpl, 0.1), 0);
  ASSERT_TRUE(write_file(path, data, steps, n, 500, dcpl, H5T_NATIVE_FLOAT)) << error_text();
  H5Pclose(dcpl);
  const auto back = read_all<float>(path, H5T_NATIVE_FLOAT, data.size());

  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, "normals", H5P_DEFAULT);
  const auto cd = stored_cd(d);
  const hsize_t stored = H5Dget_storage_size(d);
  H5Dclose(d);
  H5Fclose(f);
  ASSERT_EQ(cd.size(), std::size_t{H5Z_NORMPACK_CD_NELMTS});
  EXPECT_EQ(cd[0], 1u);
  EXPECT_EQ(cd[1], H5Z_NORMPACK_MODE_UNIT);
  EXPECT_EQ(cd[2], H5Z_NORMPACK_BY_MAX_ERROR);
  EXPECT_EQ(cd[H5Z_NORMPACK_CD_ELEM_SIZE], 4u);
  EXPECT_EQ(cd[H5Z_NORMPACK_CD_CHUNK_VECTORS], 500u);
  EXPECT_DOUBLE_EQ(word_double(&cd[H5Z_NORMPACK_CD_TARGET]), 0.1);
  const double bound = word_double(&cd[H5Z_NORMPACK_CD_BOUND]);
  EXPECT_GT(bound, 0.0);
  EXPECT_LE(bound, 0.1);
  const std::string name = cd_name(cd);
  const auto expected = normpack::best_codec(cd[H5Z_NORMPACK_CD_BITS], true);
  ASSERT_TRUE(expected.has_value());
  EXPECT_EQ(name, expected->spec.name());
  const auto codec = normpack::make_codec(expected->spec);
  EXPECT_DOUBLE_EQ(bound, (codec->error_bound() + codec->float_allowance()) * 180 / M_PI);
  // The fewest bits: one fewer would not reach the target.
  const auto fewer = normpack::best_codec(cd[H5Z_NORMPACK_CD_BITS] - 1, true);
  EXPECT_GT((normpack::make_codec(fewer->spec)->error_bound()) * 180 / M_PI, 0.1 - 1e-6);
  const double worst = max_angle_deg(data, back);
  EXPECT_LE(worst, bound) << name;
  EXPECT_GT(worst, 0.0);  // lossy: the filter really ran
  EXPECT_LT(stored, data.size() * sizeof(float) * cd[H5Z_NORMPACK_CD_BITS] / 96 + 4096);
}

TEST_F(Hdf5Filter, Float64ArrayElementsByBits) {
  const hsize_t steps = 2, n = 700;
  const auto f32 = random_normals(steps * n, 2);
  const std::vector<double> data(f32.begin(), f32.end());
  const auto path = temp_path("f64.h5");
  const hsize_t three = 3;
  const hid_t type = H5Tarray_create2(H5T_NATIVE_DOUBLE, 1, &three);
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t dims[2] = {steps, n}, chunk[2] = {1, 350};
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(dcpl, 2, chunk);
  ASSERT_GE(H5Pset_normpack_bits(dcpl, 22), 0);
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  const hid_t d = H5Dcreate2(file, "normals", type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  ASSERT_GE(d, 0) << error_text();
  ASSERT_GE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), 0) << error_text();
  const auto cd = stored_cd(d);
  H5Dclose(d);
  H5Sclose(space);
  H5Pclose(dcpl);
  H5Fclose(file);
  const auto back = read_all<double>(path, type, data.size());
  H5Tclose(type);
  EXPECT_EQ(cd[H5Z_NORMPACK_CD_ELEM_SIZE], 8u);
  EXPECT_EQ(cd[H5Z_NORMPACK_CD_BITS], 22u);
  EXPECT_EQ(cd[H5Z_NORMPACK_CD_CHUNK_VECTORS], 350u);
  const double worst = max_angle_deg(data, back);
  EXPECT_LE(worst, word_double(&cd[H5Z_NORMPACK_CD_BOUND]));
  EXPECT_GT(worst, 0.0);
}

TEST_F(Hdf5Filter, VectorsWithoutDirectionComeBackBitForBit) {
  auto data = random_normals(64, 3);
  const float nan = std::nanf("7"), inf = INFINITY;
  const std::vector<std::array<float, 3>> odd = {{0, 0, 0}, {-0.f, 0, -0.f}, {nan, 1, 0}, {inf, 0, 0}, {1, -inf, 2}};
  for (std::size_t k = 0; k < odd.size(); ++k) std::memcpy(&data[3 * (k * 11 + 1)], odd[k].data(), 12);
  const auto path = temp_path("invalid.h5");
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  ASSERT_GE(H5Pset_normpack_codec(dcpl, "barycentric:covering-34:16"), 0);
  ASSERT_TRUE(write_file(path, data, 1, 64, 32, dcpl, H5T_NATIVE_FLOAT)) << error_text();
  H5Pclose(dcpl);
  const auto back = read_all<float>(path, H5T_NATIVE_FLOAT, data.size());
  for (std::size_t k = 0; k < odd.size(); ++k)
    EXPECT_EQ(std::memcmp(&back[3 * (k * 11 + 1)], odd[k].data(), 12), 0) << "vector " << k * 11 + 1;
}

// A program that exits with the file still open: HDF5's exit handler closes
// it and flushes its chunks through the filter, after the program's static
// objects are gone. It must still write them, not crash.
TEST_F(Hdf5Filter, AFileLeftOpenAtExitIsWrittenNotCrashed) {
  const auto path = temp_path("left-open.h5");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t dims[2] = {64, 3}, chunk[2] = {16, 3};
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 2, chunk);
    H5Pset_normpack_bits(dcpl, 16);
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t d = H5Dcreate2(f, "n", H5T_NATIVE_FLOAT, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    std::vector<float> v(64 * 3, 0.0f);
    for (std::size_t i = 0; i < 64; ++i) v[3 * i + i % 3] = 1;
    H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    std::exit(0);  // d, f open
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "the writer died of signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, "n", H5P_DEFAULT);
  std::vector<float> back(64 * 3);
  EXPECT_GE(H5Dread(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, back.data()), 0);
  EXPECT_NEAR(back[3 * 5 + 2], 1.0f, 1e-2f);
  H5Dclose(d);
  H5Fclose(f);
}

TEST_F(Hdf5Filter, RefusesWhatItCannotCode) {
  const auto path = temp_path("refused.h5");
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const auto create = [&](hid_t type, hsize_t last, const std::function<herr_t(hid_t)>& set) {
    const hsize_t dims[2] = {10, last}, chunk[2] = {5, last};
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 2, chunk);
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const herr_t s = set(dcpl);
    std::string text = s < 0 ? error_text() : "";
    const hid_t d = s < 0 ? -1 : H5Dcreate2(f, "x", type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (s >= 0 && d < 0) text = error_text();
    if (d >= 0) {
      H5Dclose(d);
      H5Ldelete(f, "x", H5P_DEFAULT);
    }
    H5Sclose(space);
    H5Pclose(dcpl);
    return d >= 0 ? std::string("created") : text;
  };
  const auto deg = [](double x) { return [x](hid_t p) { return H5Pset_normpack_max_error(p, x); }; };
  EXPECT_NE(create(H5T_NATIVE_INT, 3, deg(0.1)).find("not floating point"), std::string::npos);
  EXPECT_NE(create(H5T_STD_B32LE, 3, deg(0.1)).find("not floating point"), std::string::npos);
  EXPECT_NE(create(H5T_IEEE_F32BE, 3, deg(0.1)).find("byte order"), std::string::npos);
  EXPECT_NE(create(H5T_NATIVE_FLOAT, 2, deg(0.1)).find("fastest-varying dimension is 2, not 3"), std::string::npos);
  EXPECT_NE(create(H5T_NATIVE_FLOAT, 3, deg(1e-9)).find("no codec of up to 32 bits reaches"), std::string::npos);
  EXPECT_NE(create(H5T_NATIVE_FLOAT, 3, deg(-1)).find("want a positive finite number"), std::string::npos);
  EXPECT_NE(create(H5T_NATIVE_FLOAT, 3, [](hid_t p) { return H5Pset_normpack_bits(p, 40); }).find("want 8 to 32"),
            std::string::npos);
  EXPECT_NE(create(H5T_NATIVE_FLOAT, 3, [](hid_t p) { return H5Pset_normpack_codec(p, "nope:3"); }).find("nope"),
            std::string::npos);
  EXPECT_NE(create(H5T_NATIVE_FLOAT, 3, [](hid_t p) { return H5Pset_normpack_codec(p, "octahedral:20"); })
                .find("does not cover"),
            std::string::npos);
  // Optional, as h5py adds plugin filters: still refused, not dropped.
  EXPECT_NE(create(H5T_NATIVE_FLOAT, 2,
                   [](hid_t p) {
                     const unsigned cd[3] = {1, 0, H5Z_NORMPACK_BY_BITS};
                     return H5Pset_filter(p, H5Z_FILTER_NORMPACK, H5Z_FLAG_OPTIONAL, 3, cd);
                   })
                .find("not 3"),
            std::string::npos);
  EXPECT_NE(create(H5T_NATIVE_FLOAT, 3,
                   [](hid_t p) {
                     const unsigned cd[3] = {1, H5Z_NORMPACK_MODE_VECTOR, 0};
                     return H5Pset_filter(p, H5Z_FILTER_NORMPACK, H5Z_FLAG_MANDATORY, 3, cd);
                   })
                .find("unknown vector request kind 0"),
            std::string::npos);
  EXPECT_NE(create(H5T_NATIVE_DOUBLE, 3,
                   [](hid_t p) { return H5Pset_normpack_vectors(p, 0.1, 10, 1.0, 0, 0, 0); })
                .find("float32 datasets only"),
            std::string::npos);
  EXPECT_NE(create(H5T_NATIVE_FLOAT, 3,
                   [](hid_t p) { return H5Pset_normpack_vectors(p, 0, 10, 0, 0.01, 0, 0); })
                .find("vector targets"),
            std::string::npos);
  EXPECT_NE(create(H5T_NATIVE_FLOAT, 3, [](hid_t p) { return H5Pset_normpack_vectors(p, 0.1, 10, 0, 0, 0, 0); })
                .find("no vector target"),
            std::string::npos);
  EXPECT_NE(create(H5T_NATIVE_FLOAT, 3,
                   [](hid_t p) {
                     const unsigned cd[3] = {2, 0, 0};
                     return H5Pset_filter(p, H5Z_FILTER_NORMPACK, H5Z_FLAG_MANDATORY, 3, cd);
                   })
                .find("cd_values version 2"),
            std::string::npos);
  EXPECT_EQ(create(H5T_NATIVE_FLOAT, 3, deg(0.5)), "created");
  H5Fclose(f);
}

// A corrupt or truncated chunk fails the read with an HDF5 error.
TEST_F(Hdf5Filter, CorruptChunksFailTheRead) {
  const auto data = random_normals(200, 4);
  const auto path = temp_path("corrupt.h5");
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  ASSERT_GE(H5Pset_normpack_bits(dcpl, 16), 0);
  ASSERT_TRUE(write_file(path, data, 1, 200, 100, dcpl, H5T_NATIVE_FLOAT)) << error_text();
  H5Pclose(dcpl);

  const hsize_t origin[3] = {0, 0, 0};
  std::vector<unsigned char> good;
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, "normals", H5P_DEFAULT);
    hsize_t size = 0;
    ASSERT_GE(H5Dget_chunk_storage_size(d, origin, &size), 0);
    good.resize(size);
    std::uint32_t mask = 0;
    ASSERT_GE(H5Dread_chunk(d, H5P_DEFAULT, origin, &mask, good.data()), 0);
    H5Dclose(d);
    H5Fclose(f);
  }
  const auto attempt = [&](std::vector<unsigned char> chunk) {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, "normals", H5P_DEFAULT);
    EXPECT_GE(H5Dwrite_chunk(d, H5P_DEFAULT, 0, origin, chunk.size(), chunk.data()), 0);
    H5Dclose(d);
    H5Fclose(f);
    std::string result;
    read_all<float>(path, H5T_NATIVE_FLOAT, data.size(), &result);
    return result;
  };
  EXPECT_EQ(attempt(good), "read");
  auto flipped = good;
  flipped[flipped.size() / 2] ^= 0x10;
  EXPECT_NE(attempt(flipped).find("checksum mismatch"), std::string::npos);
  EXPECT_NE(attempt({good.begin(), good.end() - 9}).find("normpack chunk"), std::string::npos);
  EXPECT_NE(attempt({good.begin(), good.begin() + 10}).find("truncated"), std::string::npos);
  EXPECT_NE(attempt(std::vector<unsigned char>(good.size(), 0x5a)).find("bad magic"), std::string::npos);
}

// With the chunk cache off, each read decodes exactly the chunks it touches.
TEST_F(Hdf5Filter, HyperslabReadsDecodeOnlyTheChunksTheyTouch) {
  const hsize_t steps = 6, n = 1024, chunk_n = 256;
  const auto data = random_normals(steps * n, 5);
  const auto path = temp_path("hyperslab.h5");
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  ASSERT_GE(H5Pset_normpack_max_error(dcpl, 0.5), 0);
  ASSERT_TRUE(write_file(path, data, steps, n, chunk_n, dcpl, H5T_NATIVE_FLOAT)) << error_text();
  H5Pclose(dcpl);

  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t dapl = H5Pcreate(H5P_DATASET_ACCESS);
  H5Pset_chunk_cache(dapl, 0, 0, 1.0);
  const hid_t d = H5Dopen2(f, "normals", dapl);
  const hid_t fspace = H5Dget_space(d);
  const auto read = [&](hsize_t t0, hsize_t nt, hsize_t i0, hsize_t ni) {
    const hsize_t start[3] = {t0, i0, 0}, count[3] = {nt, ni, 3};
    H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr);
    const hid_t mspace = H5Screate_simple(3, count, nullptr);
    std::vector<float> out(nt * ni * 3);
    const auto before = H5Z_normpack_chunks_decoded();
    EXPECT_GE(H5Dread(d, H5T_NATIVE_FLOAT, mspace, fspace, H5P_DEFAULT, out.data()), 0);
    H5Sclose(mspace);
    return H5Z_normpack_chunks_decoded() - before;
  };
  EXPECT_EQ(read(2, 1, 0, n), 4u);          // one time step: its 4 chunks
  EXPECT_EQ(read(0, steps, 300, 100), 6u);  // vectors 300..399 of every step: one chunk a step
  EXPECT_EQ(read(0, steps, 250, 20), 12u);  // across a chunk border: two a step
  EXPECT_EQ(read(5, 1, 1000, 1), 1u);
  H5Sclose(fspace);
  H5Dclose(d);
  H5Pclose(dapl);
  H5Fclose(f);
}

// Vector mode: magnitudes and directions within the stored codec's
// certified bounds; what it cannot code kept bit for bit.
TEST_F(Hdf5Filter, VectorModeRoundTripWithinItsBounds) {
  const hsize_t steps = 2, n = 3000;
  auto data = random_normals(steps * n, 10);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> logm(std::log(0.01), std::log(10.0));
  for (std::size_t i = 0; i < steps * n; ++i) {
    const float m = float(std::exp(logm(rng)));
    for (int k = 0; k < 3; ++k) data[3 * i + k] *= m;
  }
  const std::vector<std::array<float, 3>> kept = {{0, 0, 0}, {-0.f, 0, 0}, {std::nanf(""), 0, 1}, {100, 0, 0},
                                                  {0.001f, 0, 0}};
  for (std::size_t k = 0; k < kept.size(); ++k) std::memcpy(&data[3 * (k * 13 + 2)], kept[k].data(), 12);
  const auto path = temp_path("vectors.h5");
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  ASSERT_GE(H5Pset_normpack_vectors(dcpl, 0.01, 10, 0.5, 0, 0, 0.01), 0);
  ASSERT_TRUE(write_file(path, data, steps, n, 1000, dcpl, H5T_NATIVE_FLOAT)) << error_text();
  H5Pclose(dcpl);
  const auto back = read_all<float>(path, H5T_NATIVE_FLOAT, data.size());
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, "normals", H5P_DEFAULT);
  const auto cd = stored_cd(d);
  H5Dclose(d);
  H5Fclose(f);
  ASSERT_EQ(cd.size(), std::size_t{H5Z_NORMPACK_CD_NELMTS_VECTOR});
  EXPECT_EQ(cd[1], H5Z_NORMPACK_MODE_VECTOR);
  EXPECT_EQ(cd[2], H5Z_NORMPACK_BY_VECTOR_SPEC);
  EXPECT_EQ(cd[H5Z_NORMPACK_CD_CHUNK_VECTORS], 1000u);
  normpack::VectorCodecSpec spec;
  const std::string direction = cd_name(cd);
  spec.direction = {direction.substr(0, direction.find(':')),
                    direction.substr(direction.find(':') + 1, direction.rfind(':') - direction.find(':') - 1),
                    cd[H5Z_NORMPACK_CD_BITS]};
  spec.scale = static_cast<normpack::MagnitudeScale>(cd[H5Z_NORMPACK_CD_VSCALE] & 0xff);
  spec.magnitude_bits = cd[H5Z_NORMPACK_CD_VSCALE] >> 8;
  spec.min_magnitude = word_double(&cd[H5Z_NORMPACK_CD_VLO]);
  spec.max_magnitude = word_double(&cd[H5Z_NORMPACK_CD_VHI]);
  spec.magnitude_step = word_double(&cd[H5Z_NORMPACK_CD_VSTEP]);
  EXPECT_EQ(spec.scale, normpack::MagnitudeScale::logarithmic);
  EXPECT_EQ(spec.min_magnitude, 0.01);
  EXPECT_EQ(spec.max_magnitude, 10.0);
  const normpack::VectorCodec codec(spec);
  const auto& b = codec.bounds();
  EXPECT_LE(b.max_angle * 180 / M_PI, 0.5);
  ASSERT_TRUE(b.max_rel_error.has_value());
  EXPECT_LE(*b.max_rel_error, 0.01);
  double worst_angle = 0, worst_rel = 0;
  for (std::size_t i = 0; i < steps * n; ++i) {
    if (i % 13 == 2 && i / 13 < kept.size()) {
      EXPECT_EQ(std::memcmp(&back[3 * i], kept[i / 13].data(), 12), 0) << "vector " << i;
      continue;
    }
    const std::vector<float> a(&data[3 * i], &data[3 * i] + 3), c(&back[3 * i], &back[3 * i] + 3);
    worst_angle = std::max(worst_angle, max_angle_deg(a, c));
    const double dx = a[0] - c[0], dy = a[1] - c[1], dz = a[2] - c[2];
    worst_rel = std::max(worst_rel, std::sqrt(dx * dx + dy * dy + dz * dz) /
                                        std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]));
  }
  EXPECT_LE(worst_angle, b.max_angle * 180 / M_PI);
  EXPECT_LE(worst_rel, *b.max_rel_error);
  EXPECT_GT(worst_rel, 0.0);
}

// Files store methods and bases by number: every method and base the library
// has must have one, and the numbers must name them back.
TEST(Hdf5FilterNumbers, EveryMethodAndBaseHasANumber) {
  for (const auto& m : normpack::codec_methods()) {
    const std::string name = m.name + (m.takes_base ? ":icosahedron" : "") + ":12";
    unsigned method = 0, base = 99, bits = 0;
    ASSERT_GE(H5Z_normpack_codec_numbers(name.c_str(), &method, &base, &bits), 0) << m.name;
    EXPECT_EQ(H5Z_normpack_method_name(method), m.name);
    EXPECT_EQ(bits, 12u);
    EXPECT_EQ(base, m.takes_base ? 5u : 0u);
  }
  for (const auto& entry : normpack::catalogue()) {
    const std::string name = "barycentric:" + entry.name + ":20";
    unsigned method = 0, base = 0, bits = 0;
    ASSERT_GE(H5Z_normpack_codec_numbers(name.c_str(), &method, &base, &bits), 0) << entry.name;
    EXPECT_EQ(H5Z_normpack_base_name(base), entry.name);
  }
  for (const char* bad : {"", "barycentric", "nope:12", "barycentric:nope:12", "barycentric::12", "octahedral:0",
                          "octahedral:33", "octahedral:12x"})
    EXPECT_LT(H5Z_normpack_codec_numbers(bad, nullptr, nullptr, nullptr), 0) << bad;
  EXPECT_EQ(H5Z_normpack_method_name(0), nullptr);
  EXPECT_EQ(H5Z_normpack_method_name(1000), nullptr);
}

// The chunk decoder alone: every truncation and every flipped bit of a chunk
// is refused with a ChunkError, never decoded.
TEST(Hdf5FilterChunk, EveryTruncationAndBitFlipIsRefused) {
  using namespace normpack::h5;
  auto data = random_normals(24, 9);
  data[3] = data[4] = data[5] = 0;                    // zero: one bit
  data[9] = std::nanf("");                            // NaN: kept raw
  const auto codec = codec_for("barycentric:covering-34:16");
  const auto chunk = encode_chunk(*codec, data.data(), 24, 4);
  const auto info = inspect_chunk(chunk);
  EXPECT_EQ(info.count, 24u);
  EXPECT_EQ(info.invalid, 2u);
  EXPECT_EQ(info.zeros, 1u);
  std::vector<float> back(data.size());
  decode_chunk(chunk, info, *codec, std::as_writable_bytes(std::span(back)));
  EXPECT_EQ(std::memcmp(&back[3], &data[3], 12), 0);
  EXPECT_TRUE(std::isnan(back[9]));
  for (std::size_t k = 0; k < chunk.size(); ++k)
    EXPECT_THROW(inspect_chunk(std::span(chunk).first(k)), ChunkError) << k;
  for (std::size_t bit = 0; bit < chunk.size() * 8; ++bit) {
    auto bad = chunk;
    bad[bit / 8] ^= std::byte(1u << (bit % 8));
    EXPECT_THROW(inspect_chunk(bad), ChunkError) << bit;
  }
}

// ---- HDF5's tools, with the plugin on HDF5_PLUGIN_PATH only ----------------

std::string run(const std::string& cmd, int* status) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  while (std::size_t k = std::fread(buf, 1, sizeof buf, p)) out.append(buf, k);
  *status = ::pclose(p);
  return out;
}

// Why the tool tests cannot run here, or "" (GTEST_SKIP must be in the test
// body: in a helper it would return from the helper only).
std::string tools_missing() {
#ifdef NORMPACK_SANITIZED_BUILD
  return "h5dump and h5repack are not instrumented: they cannot load this sanitizer build's plugin "
         "(the plain build runs this test)";
#endif
  if (std::string(NORMPACK_H5DUMP).empty() || std::string(NORMPACK_H5REPACK).empty())
    return "h5dump or h5repack not found (Debian hdf5-tools)";
  return "";
}

const std::string kEnv = std::string("HDF5_PLUGIN_PATH=") + NORMPACK_HDF5_PLUGIN_DIR + " ";

TEST_F(Hdf5Filter, H5dumpShowsTheFilterAndReadsTheData) {
  if (const std::string why = tools_missing(); !why.empty()) GTEST_SKIP() << why;
  const auto data = random_normals(2 * 300, 6);
  const auto path = temp_path("dump.h5");
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  ASSERT_GE(H5Pset_normpack_max_error(dcpl, 0.2), 0);
  ASSERT_TRUE(write_file(path, data, 2, 300, 100, dcpl, H5T_NATIVE_FLOAT)) << error_text();
  H5Pclose(dcpl);
  int status = -1;
  const std::string header = run(kEnv + NORMPACK_H5DUMP + " -pH " + path.string(), &status);
  EXPECT_EQ(status, 0) << header;
  EXPECT_NE(header.find("USER_DEFINED_FILTER"), std::string::npos) << header;
  EXPECT_NE(header.find("FILTER_ID " + std::to_string(H5Z_FILTER_NORMPACK)), std::string::npos) << header;
  EXPECT_NE(header.find("normpack"), std::string::npos) << header;
  EXPECT_NE(header.find("PARAMS { 1 0 0 4 100 "), std::string::npos) << header;

  const auto bin = temp_path("dump.bin");
  const std::string dumped =
      run(kEnv + NORMPACK_H5DUMP + " -d /normals -b NATIVE -o " + bin.string() + " " + path.string(), &status);
  ASSERT_EQ(status, 0) << dumped;
  std::ifstream in(bin, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(bytes.size(), data.size() * sizeof(float));
  std::vector<float> back(data.size());
  std::memcpy(back.data(), bytes.data(), bytes.size());
  EXPECT_LE(max_angle_deg(data, back), 0.2);
  EXPECT_GT(max_angle_deg(data, back), 0.0);

  // Without the plugin h5dump cannot read the values, and says so.
  const std::string without = run("HDF5_PLUGIN_PATH=/nonexistent " + std::string(NORMPACK_H5DUMP) + " -d /normals " +
                                      path.string(),
                                  &status);
  EXPECT_NE(status, 0) << without;
}

TEST_F(Hdf5Filter, H5repackCompressesAnUncompressedFile) {
  if (const std::string why = tools_missing(); !why.empty()) GTEST_SKIP() << why;
  const auto data = random_normals(4 * 512, 7);
  const auto plain = temp_path("plain.h5"), packed = temp_path("packed.h5");
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  ASSERT_TRUE(write_file(plain, data, 4, 512, 512, dcpl, H5T_NATIVE_FLOAT)) << error_text();
  H5Pclose(dcpl);
  int status = -1;
  // 6 words: version 1, unit mode, by bits, (element size and chunk size
  // filled in by set_local), 20 bits.
  const std::string out = run(kEnv + NORMPACK_H5REPACK + " -f /normals:UD=" + std::to_string(H5Z_FILTER_NORMPACK) +
                                  ",0,6,1,0,1,0,0,20 -l /normals:CHUNK=1x128x3 " + plain.string() + " " +
                                  packed.string(),
                              &status);
  ASSERT_EQ(status, 0) << out;
  const auto back = read_all<float>(packed, H5T_NATIVE_FLOAT, data.size());
  const hid_t f = H5Fopen(packed.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, "normals", H5P_DEFAULT);
  const auto cd = stored_cd(d);
  EXPECT_LT(H5Dget_storage_size(d), data.size() * sizeof(float) * 20 / 96 + 4096);
  H5Dclose(d);
  H5Fclose(f);
  ASSERT_EQ(cd.size(), std::size_t{H5Z_NORMPACK_CD_NELMTS});
  EXPECT_EQ(cd[H5Z_NORMPACK_CD_BITS], 20u);
  EXPECT_EQ(cd[H5Z_NORMPACK_CD_CHUNK_VECTORS], 128u);
  const double worst = max_angle_deg(data, back);
  EXPECT_LE(worst, word_double(&cd[H5Z_NORMPACK_CD_BOUND]));
  EXPECT_GT(worst, 0.0);
}

}  // namespace
