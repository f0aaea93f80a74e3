// Throughput of the shader decoders through Vulkan: G normals/s of a compute
// shader decoding 2^22 codes (COUNT) (uniformly random valid ones) into float xyz,
// the best of 5 dispatches, upload and compile excluded. On lavapipe (no GPU)
// the figures are a CPU emulation and are labelled so.
//
//   normpack_gpu_bench [COUNT]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "gpu/vulkan_compute.hpp"
#include "normpack/codec.hpp"
#include "normpack/gpu.hpp"

int main(int argc, char** argv) {
  const std::size_t count = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : std::size_t{1} << 22;
  std::string why;
  auto* vk = normpack_gpu_test::Vulkan::get(why);
  if (!vk) {
    std::fprintf(stderr, "no Vulkan device: %s\n", why.c_str());
    return 77;
  }
  const std::string label = vk->cpu_device ? "CPU emulation, not a GPU figure" : "GPU";
  std::printf("Vulkan device: %s (%s); %zu codes a dispatch, best of 5\n", vk->device_name.c_str(), label.c_str(), count);
  for (const char* spec : {"octahedral::16", "octahedral::32", "barycentric:covering-34:24", "dense-barycentric:covering-34:24",
                           "dense-barycentric:covering-34:32", "table:lattice-115:16", "subdivision:icosahedron:20"}) {
    const std::string s = spec;
    const auto a = s.find(':'), b = s.rfind(':');
    const auto codec = normpack::make_codec({s.substr(0, a), s.substr(a + 1, b - a - 1),
                                             static_cast<unsigned>(std::stoul(s.substr(b + 1)))});
    const auto dec = normpack::gpu::make_shader_decoder(*codec, normpack::gpu::ShaderLanguage::glsl450);
    // Valid codes, as a vertex buffer holds: the codes of random directions.
    std::mt19937 rng(1);
    std::normal_distribution<float> g;
    std::vector<normpack::Float3> normals(count);
    for (auto& n : normals) n = {g(rng), g(rng), g(rng)};
    std::vector<std::uint32_t> codes(count);
    codec->encode(normals, codes);
    double best = 1e30;
    for (int r = 0; r < 5; ++r) {
      vk->decode(dec, codes, 1);
      best = std::min(best, vk->seconds_last);
    }
    std::printf("%-36s %8.3f ms  %7.3f G normals/s  (%s)\n", codec->name().c_str(), best * 1e3, count / best * 1e-9,
                label.c_str());
  }
  return 0;
}
