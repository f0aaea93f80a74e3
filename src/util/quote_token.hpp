// Bytes from an input file as a message shows them: the mesh readers and the
// .npk reader quote names and tokens through this one helper, so that no
// input byte reaches a terminal (or a JSON string) unescaped.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace normpack {

// `text` in single quotes for a message, cut after 40 bytes (and then its
// length said), so that a runaway token does not flood the message; bytes
// outside printable ASCII as \xHH (and a backslash doubled), so that the
// message is text a terminal shows as it is and JSON holds.
inline std::string quote_token(std::string_view text) {
  constexpr std::size_t kShown = 40;
  std::string out = "'";
  for (const char ch : text.substr(0, kShown)) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '\\') {
      out += "\\\\";  // so that "\\x41" in the text reads apart from an escaped byte
    } else if (c >= 0x20 && c < 0x7f) {
      out += ch;
    } else {
      constexpr char kHex[] = "0123456789abcdef";
      out.append("\\x").append(1, kHex[c >> 4]).append(1, kHex[c & 15]);
    }
  }
  if (text.size() > kShown) return out + "...' (" + std::to_string(text.size()) + " bytes)";
  return out + "'";
}

}  // namespace normpack
