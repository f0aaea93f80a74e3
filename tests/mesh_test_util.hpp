// Helpers for the tests/mesh/test_mesh_*.cpp suites.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "normpack/mesh.hpp"
#include "test_support.hpp"

namespace normpack_test {

inline std::string fixture(const std::string& name) { return source_dir() + "/tests/data/meshes/" + name; }
inline std::string shared_mesh(const std::string& name) { return shared_data() + "/meshes/" + name; }
// Whether ../shared/data/meshes is there: tests of the shared meshes skip
// without it (a checkout on its own has no such folder).
inline bool have_shared_meshes() { return std::filesystem::is_directory(shared_data() + "/meshes"); }
#define NORMPACK_SKIP_WITHOUT_SHARED_MESHES()                                             \
  do {                                                                                    \
    if (!::normpack_test::have_shared_meshes())                                           \
      GTEST_SKIP() << ::normpack_test::shared_data() << "/meshes is absent";              \
  } while (0)

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `f`, expecting a MeshError whose message contains `needle`; returns it.
inline normpack::MeshError expect_mesh_error(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
  } catch (const normpack::MeshError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << "message: " << e.what();
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected MeshError with '" << needle << "', got another exception: " << e.what();
    return normpack::MeshError("", 0, std::nullopt, "");
  }
  ADD_FAILURE() << "expected MeshError with '" << needle << "', nothing thrown";
  return normpack::MeshError("", 0, std::nullopt, "");
}

inline normpack::MeshError expect_bad(const std::string& bytes, const std::string& name, const std::string& needle) {
  return expect_mesh_error([&] { (void)normpack::read_mesh_from_memory(bytes, name); }, needle);
}

// Every property of every element has the same name, type and bytes.
inline void expect_same_data(const normpack::Mesh& a, const normpack::Mesh& b) {
  ASSERT_EQ(a.elements.size(), b.elements.size());
  for (std::size_t i = 0; i < a.elements.size(); ++i) {
    const auto& ea = a.elements[i];
    const auto& eb = b.elements[i];
    EXPECT_EQ(ea.name, eb.name);
    EXPECT_EQ(ea.count, eb.count);
    ASSERT_EQ(ea.properties.size(), eb.properties.size()) << ea.name;
    for (std::size_t j = 0; j < ea.properties.size(); ++j) {
      const auto& pa = ea.properties[j];
      const auto& pb = eb.properties[j];
      EXPECT_EQ(pa.name, pb.name);
      EXPECT_EQ(pa.type, pb.type) << pa.name;
      EXPECT_EQ(pa.is_list, pb.is_list) << pa.name;
      EXPECT_TRUE(pa.data == pb.data) << ea.name << "." << pa.name << " differs";
      EXPECT_EQ(pa.offsets, pb.offsets) << pa.name;
    }
  }
}

}  // namespace normpack_test
