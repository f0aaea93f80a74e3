// Compiling the test shaders with the tools CMake found (glslangValidator,
// spirv-val): each call writes its source to a fresh temporary folder.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace normpack_gpu_test {

inline std::string glslang_path() { return NORMPACK_GLSLANG; }
inline std::string spirv_val_path() { return NORMPACK_SPIRV_VAL; }

inline std::filesystem::path scratch_dir() {
  std::string templ = (std::filesystem::temp_directory_path() / "normpack-shader-XXXXXX").string();
  if (!mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed");
  return templ;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Runs `command` with its output in `log`; returns its exit status and, on
// failure, the log's text in `message`.
inline int run_tool(const std::string& command, const std::filesystem::path& log, std::string& message) {
  const int rc = std::system((command + " > '" + log.string() + "' 2>&1").c_str());
  if (rc != 0) message = command + "\n" + slurp(log);
  return rc;
}

// Compiles `source` for `stage` (vert, frag, comp) into SPIR-V: `target` is
// "-V" (Vulkan) or "-G" (OpenGL). Empty on failure, with the tool's output in `message`.
inline std::vector<std::uint32_t> compile_spirv(const std::string& source, const std::string& stage,
                                                const std::string& target, std::string& message) {
  const auto dir = scratch_dir();
  const auto src = dir / ("shader." + stage), spv = dir / "shader.spv";
  std::ofstream(src) << source;
  std::vector<std::uint32_t> words;
  if (run_tool("'" + glslang_path() + "' " + target + " -S " + stage + " -o '" + spv.string() + "' '" + src.string() + "'",
               dir / "log", message) == 0) {
    const std::string bytes = slurp(spv);
    words.resize(bytes.size() / 4);
    std::memcpy(words.data(), bytes.data(), words.size() * 4);
  }
  std::filesystem::remove_all(dir);
  return words;
}

}  // namespace normpack_gpu_test
