// A minimal Vulkan compute runner for the shader decoders, shared by the
// decode test (tests/gpu/test_gpu_vulkan.cpp) and the throughput benchmark
// (bench/bench_gpu_decode.cpp): one instance, device and queue, a discrete
// GPU where there is one, else the first device (lavapipe on a machine
// without a GPU); the decoder's words at set 0 binding 0, the codes at 1,
// the decoded floats (3 a code) at 2.
#pragma once

#include <vulkan/vulkan.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "gpu/shader_tools.hpp"
#include "normpack/gpu.hpp"

namespace normpack_gpu_test {

using normpack::gpu::ShaderDecoder;

#define VK_CHECK(call)                                                              \
  do {                                                                              \
    const VkResult vk_result_ = (call);                                             \
    if (vk_result_ != VK_SUCCESS)                                                   \
      throw std::runtime_error(std::string(#call) + " failed: VkResult " + std::to_string(vk_result_)); \
  } while (0)

inline constexpr const char* kComputeMain = R"(
layout(local_size_x = 256) in;
layout(std430, set = 0, binding = 1) readonly buffer Codes { uint codes[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Decoded { float decoded[]; };
layout(push_constant) uniform Push { uint count; } push;
void main() {
  uint stride = gl_NumWorkGroups.x * 256u;
  for (uint i = gl_GlobalInvocationID.x; i < push.count; i += stride) {
    vec3 n = normpack_decode(codes[i]);
    decoded[3u * i] = n.x;
    decoded[3u * i + 1u] = n.y;
    decoded[3u * i + 2u] = n.z;
  }
}
)";

// One instance, device and queue for the whole test program.
class Vulkan {
 public:
  static Vulkan* get(std::string& why) {
    static std::string reason;
    static Vulkan* instance = [] {
      try {
        return new Vulkan();
      } catch (const std::exception& e) {
        reason = e.what();
        return static_cast<Vulkan*>(nullptr);
      }
    }();
    why = reason;
    return instance;
  }
  std::string device_name;
  bool cpu_device = false;  // VK_PHYSICAL_DEVICE_TYPE_CPU: lavapipe, an emulation on the CPU
  double seconds_last = 0;

  // Decodes `codes` in a compute shader; `dispatches` > 1 repeats the
  // dispatch (for timing: seconds_last is the last one's submit-to-idle time).
  std::vector<float> decode(const ShaderDecoder& dec, const std::vector<std::uint32_t>& codes, int dispatches = 1) {
    const VkPipeline pipeline = pipeline_for(dec.version + dec.source + kComputeMain);
    Buffer words = make_buffer(std::max<std::size_t>(4, dec.words.size() * 4));
    Buffer in = make_buffer(codes.size() * 4), out = make_buffer(codes.size() * 12);
    if (!dec.words.empty()) std::memcpy(words.map, dec.words.data(), dec.words.size() * 4);
    std::memcpy(in.map, codes.data(), codes.size() * 4);

    VkDescriptorSetAllocateInfo dsai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    dsai.descriptorPool = pool_;
    dsai.descriptorSetCount = 1;
    dsai.pSetLayouts = &set_layout_;
    VkDescriptorSet set;
    VK_CHECK(vkAllocateDescriptorSets(device_, &dsai, &set));
    VkDescriptorBufferInfo infos[3] = {{words.buffer, 0, VK_WHOLE_SIZE}, {in.buffer, 0, VK_WHOLE_SIZE},
                                       {out.buffer, 0, VK_WHOLE_SIZE}};
    VkWriteDescriptorSet writes[3];
    for (std::uint32_t b = 0; b < 3; ++b) {
      writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      writes[b].dstSet = set;
      writes[b].dstBinding = b;
      writes[b].descriptorCount = 1;
      writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[b].pBufferInfo = &infos[b];
    }
    vkUpdateDescriptorSets(device_, 3, writes, 0, nullptr);

    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    VK_CHECK(vkBeginCommandBuffer(commands_, &begin));
    vkCmdBindPipeline(commands_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    vkCmdBindDescriptorSets(commands_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_layout_, 0, 1, &set, 0, nullptr);
    const std::uint32_t count = static_cast<std::uint32_t>(codes.size());
    vkCmdPushConstants(commands_, pipeline_layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, 4, &count);
    vkCmdDispatch(commands_, std::min<std::uint32_t>((count + 255) / 256, 65535), 1, 1);
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(commands_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0,
                         nullptr, 0, nullptr);
    VK_CHECK(vkEndCommandBuffer(commands_));
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &commands_;
    for (int d = 0; d < dispatches; ++d) {
      const auto t0 = std::chrono::steady_clock::now();
      VK_CHECK(vkQueueSubmit(queue_, 1, &submit, VK_NULL_HANDLE));
      VK_CHECK(vkQueueWaitIdle(queue_));
      seconds_last = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    std::vector<float> result(3 * codes.size());
    invalidate(out);
    std::memcpy(result.data(), out.map, result.size() * 4);

    VK_CHECK(vkResetCommandPool(device_, command_pool_, 0));
    VK_CHECK(vkResetDescriptorPool(device_, pool_, 0));
    for (Buffer* b : {&words, &in, &out}) destroy(*b);
    return result;
  }

 private:
  struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    void* map = nullptr;
  };

  Vulkan() {
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "normpack test_gpu_vulkan";
    app.apiVersion = VK_API_VERSION_1_1;
    VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ici.pApplicationInfo = &app;
    if (vkCreateInstance(&ici, nullptr, &instance_) != VK_SUCCESS)
      throw std::runtime_error("no Vulkan driver: vkCreateInstance failed (install mesa-vulkan-drivers for lavapipe)");
    std::uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance_, &n, nullptr);
    if (n == 0) throw std::runtime_error("no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
    std::vector<VkPhysicalDevice> devices(n);
    vkEnumeratePhysicalDevices(instance_, &n, devices.data());
    // A real GPU first where there is one (the device tool's), else the CPU's lavapipe.
    physical_ = devices[0];
    for (VkPhysicalDevice d : devices) {
      VkPhysicalDeviceProperties p;
      vkGetPhysicalDeviceProperties(d, &p);
      if (p.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU) physical_ = d;
    }
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(physical_, &props);
    device_name = props.deviceName;
    cpu_device = props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
    std::uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &families, nullptr);
    std::vector<VkQueueFamilyProperties> fp(families);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &families, fp.data());
    std::optional<std::uint32_t> family;
    for (std::uint32_t f = 0; f < families && !family; ++f)
      if (fp[f].queueFlags & VK_QUEUE_COMPUTE_BIT) family = f;
    if (!family) throw std::runtime_error("Vulkan device " + device_name + " has no compute queue");
    const float priority = 1;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = *family;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    VK_CHECK(vkCreateDevice(physical_, &dci, nullptr, &device_));
    vkGetDeviceQueue(device_, *family, 0, &queue_);
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);

    VkDescriptorSetLayoutBinding bindings[3];
    for (std::uint32_t b = 0; b < 3; ++b)
      bindings[b] = {b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo dslci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    dslci.bindingCount = 3;
    dslci.pBindings = bindings;
    VK_CHECK(vkCreateDescriptorSetLayout(device_, &dslci, nullptr, &set_layout_));
    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, 4};
    VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    plci.setLayoutCount = 1;
    plci.pSetLayouts = &set_layout_;
    plci.pushConstantRangeCount = 1;
    plci.pPushConstantRanges = &range;
    VK_CHECK(vkCreatePipelineLayout(device_, &plci, nullptr, &pipeline_layout_));
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 3};
    VkDescriptorPoolCreateInfo dpci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    dpci.maxSets = 1;
    dpci.poolSizeCount = 1;
    dpci.pPoolSizes = &size;
    VK_CHECK(vkCreateDescriptorPool(device_, &dpci, nullptr, &pool_));
    VkCommandPoolCreateInfo cpci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    cpci.queueFamilyIndex = *family;
    VK_CHECK(vkCreateCommandPool(device_, &cpci, nullptr, &command_pool_));
    VkCommandBufferAllocateInfo cbai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    cbai.commandPool = command_pool_;
    cbai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    cbai.commandBufferCount = 1;
    VK_CHECK(vkAllocateCommandBuffers(device_, &cbai, &commands_));
  }

  // One pipeline a source, kept for the program's life (a trial decodes
  // twice with the same one: its codes, then the round trip's).
  VkPipeline pipeline_for(const std::string& source) {
    if (const auto it = pipelines_.find(source); it != pipelines_.end()) return it->second;
    std::string message;
    const auto spirv = compile_spirv(source, "comp", "-V", message);
    if (spirv.empty()) throw std::runtime_error("glslangValidator failed:\n" + message);
    VkShaderModuleCreateInfo smci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    smci.codeSize = spirv.size() * 4;
    smci.pCode = spirv.data();
    VkShaderModule module;
    VK_CHECK(vkCreateShaderModule(device_, &smci, nullptr, &module));
    VkComputePipelineCreateInfo cpci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    cpci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    cpci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cpci.stage.module = module;
    cpci.stage.pName = "main";
    cpci.layout = pipeline_layout_;
    VkPipeline pipeline;
    VK_CHECK(vkCreateComputePipelines(device_, VK_NULL_HANDLE, 1, &cpci, nullptr, &pipeline));
    vkDestroyShaderModule(device_, module, nullptr);
    return pipelines_[source] = pipeline;
  }

  Buffer make_buffer(std::size_t bytes) {
    Buffer b;
    VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bci.size = bytes;
    bci.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    VK_CHECK(vkCreateBuffer(device_, &bci, nullptr, &b.buffer));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device_, b.buffer, &req);
    const VkMemoryPropertyFlags want = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    std::optional<std::uint32_t> type;
    for (std::uint32_t t = 0; t < memory_.memoryTypeCount && !type; ++t)
      if ((req.memoryTypeBits & (1u << t)) && (memory_.memoryTypes[t].propertyFlags & want) == want) type = t;
    if (!type) throw std::runtime_error("no host-visible coherent Vulkan memory");
    VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = *type;
    VK_CHECK(vkAllocateMemory(device_, &mai, nullptr, &b.memory));
    VK_CHECK(vkBindBufferMemory(device_, b.buffer, b.memory, 0));
    VK_CHECK(vkMapMemory(device_, b.memory, 0, VK_WHOLE_SIZE, 0, &b.map));
    return b;
  }
  void invalidate(const Buffer&) {}  // coherent memory: nothing to do
  void destroy(Buffer& b) {
    vkUnmapMemory(device_, b.memory);
    vkDestroyBuffer(device_, b.buffer, nullptr);
    vkFreeMemory(device_, b.memory, nullptr);
  }

  VkInstance instance_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory_{};
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout pipeline_layout_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkCommandBuffer commands_ = VK_NULL_HANDLE;
  std::map<std::string, VkPipeline> pipelines_;
};

}  // namespace normpack_gpu_test
