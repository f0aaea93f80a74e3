// targets.hpp. Compiled once per target like the kernel files, with the same
// targets left out (src/CMakeLists.txt), so that the target it reports is the
// one their dispatch picks.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/targets.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "kernels/targets.hpp"

HWY_BEFORE_NAMESPACE();
namespace normpack::simd {
namespace HWY_NAMESPACE {

std::int64_t Target() { return HWY_TARGET; }

}  // namespace HWY_NAMESPACE
}  // namespace normpack::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace normpack::simd {

HWY_EXPORT(Target);

std::vector<std::int64_t> compiled_targets() { return hwy::SupportedAndGeneratedTargets(); }
std::string target_name(std::int64_t target) { return hwy::TargetName(target); }
void force_target(std::int64_t target) { hwy::SetSupportedTargetsForTest(target); }
std::string current_target_name() { return hwy::TargetName(HWY_DYNAMIC_DISPATCH(Target)()); }

}  // namespace normpack::simd
#endif  // HWY_ONCE
