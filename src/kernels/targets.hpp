// The Highway targets of the SIMD kernels (every kernels/*.cpp is compiled
// once per target and dispatched at run time to the best one the CPU runs),
// for tests, benchmarks and `normpack bench`: the targets this binary holds
// that this CPU runs, their names, and forcing one.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace normpack::simd {

std::vector<std::int64_t> compiled_targets();
std::string target_name(std::int64_t target);
// Every kernel dispatches to `target` from now on (0: back to the best).
void force_target(std::int64_t target);
// The target the kernels dispatch to now.
std::string current_target_name();

}  // namespace normpack::simd
