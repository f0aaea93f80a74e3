// The shaders/ files, embedded at build time (cmake/embed_shaders.cmake).
#pragma once

#include <string_view>

namespace normpack::gpu {

// The text of shaders/<name>, or empty for an unknown name.
std::string_view embedded_shader(std::string_view name);

}  // namespace normpack::gpu
