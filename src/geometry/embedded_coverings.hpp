// Point sets of the spherical coverings in data/coverings, compiled in.
#pragma once

#include <string_view>
#include <vector>

namespace normpack {

struct EmbeddedCovering {
  std::string_view name;  // the file's stem, e.g. "covering-17"
  std::string_view text;  // the file's contents
};

const std::vector<EmbeddedCovering>& embedded_coverings();

}  // namespace normpack
