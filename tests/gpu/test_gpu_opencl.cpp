// The shader decoders' OpenCL C through a real OpenCL implementation (pocl
// on the CPU in CI): the codes of gpu_cases.hpp, checked against the CPU
// decode and gpu_allowance, built twice: with the default options, and with
// -cl-fp32-correctly-rounded-divide-sqrt, where the lattice and table
// decodes must be the CPU's bit for bit. Skips, naming what is missing,
// without an OpenCL platform or device.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "gpu/gpu_cases.hpp"

#if NORMPACK_HAVE_OPENCL
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>
#endif

namespace {

using normpack::gpu::ShaderDecoder;
using normpack::gpu::ShaderLanguage;

#if NORMPACK_HAVE_OPENCL

const char* kKernel = R"(
__kernel void normpack_test_decode(__global const uint* normpack_words, __global const uint* codes,
                                   __global float* decoded, uint count) {
  uint i = get_global_id(0);
  if (i < count) {
    float3 n = normpack_decode(codes[i], normpack_words);
    decoded[3 * i] = n.x;
    decoded[3 * i + 1] = n.y;
    decoded[3 * i + 2] = n.z;
  }
}
)";

void cl_check(cl_int err, const char* what) {
  if (err != CL_SUCCESS) throw std::runtime_error(std::string(what) + " failed: OpenCL error " + std::to_string(err));
}

class OpenCl {
 public:
  static OpenCl* get(std::string& why) {
    static std::string reason;
    static OpenCl* instance = [] {
      try {
        return new OpenCl();
      } catch (const std::exception& e) {
        reason = e.what();
        return static_cast<OpenCl*>(nullptr);
      }
    }();
    why = reason;
    return instance;
  }
  std::string device_name;
  bool correctly_rounded = false;  // the device offers -cl-fp32-correctly-rounded-divide-sqrt

  std::vector<float> decode(const ShaderDecoder& dec, const std::vector<std::uint32_t>& codes, bool rounded) {
    cl_int err;
    cl_kernel kernel = kernel_for(dec.source + kKernel, rounded);
    const std::vector<std::uint32_t> one{0};
    const auto& words = dec.words.empty() ? one : dec.words;
    cl_mem w = clCreateBuffer(context_, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, words.size() * 4,
                              const_cast<std::uint32_t*>(words.data()), &err);
    cl_check(err, "clCreateBuffer");
    cl_mem in = clCreateBuffer(context_, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, codes.size() * 4,
                               const_cast<std::uint32_t*>(codes.data()), &err);
    cl_check(err, "clCreateBuffer");
    cl_mem out = clCreateBuffer(context_, CL_MEM_WRITE_ONLY, codes.size() * 12, nullptr, &err);
    cl_check(err, "clCreateBuffer");
    const cl_uint count = static_cast<cl_uint>(codes.size());
    cl_check(clSetKernelArg(kernel, 0, sizeof w, &w), "clSetKernelArg");
    cl_check(clSetKernelArg(kernel, 1, sizeof in, &in), "clSetKernelArg");
    cl_check(clSetKernelArg(kernel, 2, sizeof out, &out), "clSetKernelArg");
    cl_check(clSetKernelArg(kernel, 3, sizeof count, &count), "clSetKernelArg");
    const std::size_t global = (codes.size() + 63) / 64 * 64, local = 64;
    cl_check(clEnqueueNDRangeKernel(queue_, kernel, 1, nullptr, &global, &local, 0, nullptr, nullptr),
             "clEnqueueNDRangeKernel");
    std::vector<float> result(3 * codes.size());
    cl_check(clEnqueueReadBuffer(queue_, out, CL_TRUE, 0, result.size() * 4, result.data(), 0, nullptr, nullptr),
             "clEnqueueReadBuffer");
    for (cl_mem m : {w, in, out}) clReleaseMemObject(m);
    return result;
  }

 private:
  // One program a source and build option, kept for the program's life (a
  // trial decodes twice with the same one).
  cl_kernel kernel_for(const std::string& text, bool rounded) {
    const std::string key = (rounded ? "1" : "0") + text;
    if (const auto it = kernels_.find(key); it != kernels_.end()) return it->second;
    const char* src = text.c_str();
    cl_int err;
    cl_program program = clCreateProgramWithSource(context_, 1, &src, nullptr, &err);
    cl_check(err, "clCreateProgramWithSource");
    err = clBuildProgram(program, 1, &device_, rounded ? "-cl-fp32-correctly-rounded-divide-sqrt" : "", nullptr, nullptr);
    if (err != CL_SUCCESS) {
      std::size_t size = 0;
      clGetProgramBuildInfo(program, device_, CL_PROGRAM_BUILD_LOG, 0, nullptr, &size);
      std::string log(size, '\0');
      clGetProgramBuildInfo(program, device_, CL_PROGRAM_BUILD_LOG, size, log.data(), nullptr);
      clReleaseProgram(program);
      throw std::runtime_error("clBuildProgram failed:\n" + log);
    }
    cl_kernel kernel = clCreateKernel(program, "normpack_test_decode", &err);
    cl_check(err, "clCreateKernel");
    clReleaseProgram(program);  // the kernel holds it
    return kernels_[key] = kernel;
  }

  OpenCl() {
    cl_uint platforms = 0;
    if (clGetPlatformIDs(0, nullptr, &platforms) != CL_SUCCESS || platforms == 0)
      throw std::runtime_error("no OpenCL platform found (install pocl-opencl-icd for pocl)");
    std::vector<cl_platform_id> ids(platforms);
    clGetPlatformIDs(platforms, ids.data(), nullptr);
    cl_uint n = 0;
    for (cl_platform_id p : ids)
      if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 1, &device_, &n) == CL_SUCCESS && n) break;
    if (!n) throw std::runtime_error("no OpenCL device found (install pocl-opencl-icd for pocl)");
    char name[256] = {};
    clGetDeviceInfo(device_, CL_DEVICE_NAME, sizeof name - 1, name, nullptr);
    device_name = name;
    cl_device_fp_config fp = 0;
    clGetDeviceInfo(device_, CL_DEVICE_SINGLE_FP_CONFIG, sizeof fp, &fp, nullptr);
    correctly_rounded = fp & CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT;
    cl_int err;
    context_ = clCreateContext(nullptr, 1, &device_, nullptr, nullptr, &err);
    cl_check(err, "clCreateContext");
    queue_ = clCreateCommandQueue(context_, device_, 0, &err);
    cl_check(err, "clCreateCommandQueue");
  }

  cl_device_id device_ = nullptr;
  cl_context context_ = nullptr;
  cl_command_queue queue_ = nullptr;
  std::map<std::string, cl_kernel> kernels_;
};

void run_decoder(const std::string& decoder, bool every) {
  std::string why;
  OpenCl* cl = OpenCl::get(why);
  if (!cl) GTEST_SKIP() << why;
  std::printf("OpenCL device: %s\n", cl->device_name.c_str());
  std::vector<normpack_gpu_test::Variant> variants{
      {"opencl", false, [&](const ShaderDecoder& dec, const std::vector<std::uint32_t>& codes) {
         return cl->decode(dec, codes, false);
       }}};
  // Correctly rounded division and square root and no contraction: every
  // operation the CPU decode's, so its bits, except the octahedral decode's
  // (the CPU normalises in double).
  if (!cl->correctly_rounded)
    std::printf("OpenCL device %s has no correctly rounded divide and sqrt: the bit-for-bit half not run\n",
                cl->device_name.c_str());
  else if (decoder != "octahedral")
    variants.push_back({"opencl-correctly-rounded", true,
                        [&](const ShaderDecoder& dec, const std::vector<std::uint32_t>& codes) {
                          return cl->decode(dec, codes, true);
                        }});
  normpack_gpu_test::run_trials(decoder, every, ShaderLanguage::opencl_c, variants);
}

void run_broken() {
  std::string why;
  OpenCl* cl = OpenCl::get(why);
  if (!cl) GTEST_SKIP() << why;
  normpack_gpu_test::check_broken_decoder_is_caught(
      [&](const ShaderDecoder& dec, const std::vector<std::uint32_t>& codes) { return cl->decode(dec, codes, false); },
      ShaderLanguage::opencl_c);
}

#else

void run_broken() {
  GTEST_SKIP() << "built without OpenCL: CMake found no OpenCL loader and headers (Debian ocl-icd-opencl-dev, "
                  "opencl-c-headers)";
}

void run_decoder(const std::string&, bool) {
  GTEST_SKIP() << "built without OpenCL: CMake found no OpenCL loader and headers (Debian ocl-icd-opencl-dev, "
                  "opencl-c-headers)";
}

#endif

TEST(gpu_opencl_decode, a_broken_decoder_constant_is_caught) { run_broken(); }
TEST(gpu_opencl_decode, octahedral_every_code_to_16_bits) { run_decoder("octahedral", true); }
TEST(gpu_opencl_decode, octahedral_sampled_at_24_and_32_bits) { run_decoder("octahedral", false); }
TEST(gpu_opencl_decode, barycentric_every_code_to_16_bits) { run_decoder("barycentric", true); }
TEST(gpu_opencl_decode, barycentric_sampled_at_24_and_32_bits) { run_decoder("barycentric", false); }
TEST(gpu_opencl_decode, dense_barycentric_every_code_to_16_bits) { run_decoder("dense-barycentric", true); }
TEST(gpu_opencl_decode, dense_barycentric_sampled_at_24_and_32_bits) { run_decoder("dense-barycentric", false); }
TEST(gpu_opencl_decode, table_every_code_to_16_bits) { run_decoder("table", true); }
TEST(gpu_opencl_decode, table_sampled_at_24_and_32_bits) { run_decoder("table", false); }

}  // namespace
