// The shader decoders through a real Vulkan implementation (Mesa's lavapipe
// in CI, any GPU where one is found): a compute shader decodes every code to
// 16 bits and >= 4 M sampled codes at 24 and 32 bits per decoder, checked
// against the CPU decode and gpu_allowance (gpu_cases.hpp). Skips, naming
// what is missing, without a Vulkan loader, device or glslangValidator.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gpu/gpu_cases.hpp"
#include "gpu/shader_tools.hpp"

#if NORMPACK_HAVE_VULKAN
#include "gpu/vulkan_compute.hpp"
#endif

// Under LeakSanitizer (the ASan stage of scripts/test.sh): Mesa 22.3's
// lavapipe loses 48-byte allocations of its own (40 in this program), past
// any handle the test holds; suppressed for that library only, so that a
// leak of the test's or normpack's own still fails.
extern "C" const char* __lsan_default_suppressions() { return "leak:libvulkan_lvp.so\n"; }

namespace {

using normpack::gpu::ShaderDecoder;
using normpack::gpu::ShaderLanguage;

#if NORMPACK_HAVE_VULKAN

using normpack_gpu_test::Vulkan;

void run_decoder(const std::string& decoder, bool every) {
  if (normpack_gpu_test::glslang_path().empty()) GTEST_SKIP() << "glslangValidator not found (Debian glslang-tools)";
  std::string why;
  Vulkan* vk = Vulkan::get(why);
  if (!vk) GTEST_SKIP() << why;
  std::printf("Vulkan device: %s\n", vk->device_name.c_str());
  normpack_gpu_test::run_trials(decoder, every, ShaderLanguage::glsl450,
                                {{"vulkan", false, [&](const ShaderDecoder& dec, const std::vector<std::uint32_t>& codes) {
                                    return vk->decode(dec, codes);
                                  }}});
}

void run_broken() {
  if (normpack_gpu_test::glslang_path().empty()) GTEST_SKIP() << "glslangValidator not found (Debian glslang-tools)";
  std::string why;
  Vulkan* vk = Vulkan::get(why);
  if (!vk) GTEST_SKIP() << why;
  normpack_gpu_test::check_broken_decoder_is_caught(
      [&](const ShaderDecoder& dec, const std::vector<std::uint32_t>& codes) { return vk->decode(dec, codes); },
      ShaderLanguage::glsl450);
}

#else

void run_broken() {
  GTEST_SKIP() << "built without Vulkan: CMake found no Vulkan loader and headers (Debian libvulkan-dev)";
}

void run_decoder(const std::string&, bool) {
  GTEST_SKIP() << "built without Vulkan: CMake found no Vulkan loader and headers (Debian libvulkan-dev)";
}

#endif

TEST(gpu_vulkan_decode, a_broken_decoder_constant_is_caught) { run_broken(); }
TEST(gpu_vulkan_decode, octahedral_every_code_to_16_bits) { run_decoder("octahedral", true); }
TEST(gpu_vulkan_decode, octahedral_sampled_at_24_and_32_bits) { run_decoder("octahedral", false); }
TEST(gpu_vulkan_decode, barycentric_every_code_to_16_bits) { run_decoder("barycentric", true); }
TEST(gpu_vulkan_decode, barycentric_sampled_at_24_and_32_bits) { run_decoder("barycentric", false); }
TEST(gpu_vulkan_decode, dense_barycentric_every_code_to_16_bits) { run_decoder("dense-barycentric", true); }
TEST(gpu_vulkan_decode, dense_barycentric_sampled_at_24_and_32_bits) { run_decoder("dense-barycentric", false); }
TEST(gpu_vulkan_decode, table_every_code_to_16_bits) { run_decoder("table", true); }
TEST(gpu_vulkan_decode, table_sampled_at_24_and_32_bits) { run_decoder("table", false); }

}  // namespace
