// JSON on standard output.
#include "json_output.hpp"

#include <iostream>

namespace normpack::cli {

// Bytes that are not UTF-8 (a file name, text quoted from a file) become
// U+FFFD rather than an exception after the work is done.
void print_json(const nlohmann::json& j) {
  std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
}

}  // namespace normpack::cli
