// Shared helpers for the test suite.
#pragma once

#include <gtest/gtest.h>

#include <cctype>
#include <cstddef>
#include <cstdlib>
#include <exception>
#include <random>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include "normpack/vec3.hpp"

namespace normpack_test {

// Divisor for the sizes of heavy randomized tests: 1 in the plain build, more
// under sanitizers (which run the same tests at a fraction of the size).
constexpr std::size_t scale() { return NORMPACK_TEST_SCALE; }

inline std::string source_dir() { return NORMPACK_SOURCE_DIR; }
inline std::string shared_data() { return NORMPACK_SHARED_DATA; }
// NORMPACK_TEST_CLI, when set, names another build of the tool (to run a
// new test against the code before a fix).
inline std::string cli_path() {
  const char* other = std::getenv("NORMPACK_TEST_CLI");
  return other && *other ? other : NORMPACK_CLI;
}

// A codec under test, as make_codec takes it, and its names: "method/base/bits"
// for messages, and the same with every other character '_' for test names.
struct CodecConfig {
  const char* method;
  const char* base;
  unsigned bits;
};
inline std::string label(const CodecConfig& c) {
  return std::string(c.method) + "/" + c.base + "/" + std::to_string(c.bits);
}
inline std::string test_name(const CodecConfig& c) {
  std::string s = label(c);
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return s;
}

// Uniform random unit vector (Marsaglia-style normal deviates).
inline normpack::Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  for (;;) {
    const normpack::Vec3 v{g(rng), g(rng), g(rng)};
    const double n = normpack::norm(v);
    if (n > 1e-6) return (1.0 / n) * v;
  }
}

// The message of the std::invalid_argument `f` throws ("" and a test failure
// when it throws nothing or something else).
template <class F>
std::string invalid_argument_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a " << typeid(e).name() << " instead of std::invalid_argument: " << e.what();
    return "";
  }
  ADD_FAILURE() << "did not throw";
  return "";
}

}  // namespace normpack_test
