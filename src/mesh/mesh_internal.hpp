// Shared internals of the mesh readers and writers (not installed).
#pragma once

#include <bit>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "normpack/mesh.hpp"
#include "util/quote_token.hpp"

namespace normpack::mesh_detail {

[[noreturn]] void fail_at_line(std::string_view file, std::size_t line, const std::string& what);
[[noreturn]] void fail_at_byte(std::string_view file, std::size_t offset, const std::string& what);
[[noreturn]] void fail(std::string_view file, const std::string& what);

Mesh read_ply(std::string_view bytes, std::string_view name);
Mesh read_off(std::string_view bytes, std::string_view name);
Mesh read_obj(std::string_view bytes, std::string_view name);

// Appends v in the writers' text form: "%g" style with the fewest
// significant digits (at least 6) that read back to the same value.
void append_float(std::string& out, double v, bool as_float32);
void append_integer(std::string& out, long long v);
// Appends scalar `value` of `type` (stored in host order at `p`) as text.
void append_scalar_text(std::string& out, ScalarType type, const std::byte* p);

// How a number's text reads (parse_real).
enum class RealText : std::uint8_t { ok, not_a_number, out_of_range };
// Reads the whole of `text` (one optional '+', then what std::from_chars
// reads: decimal, "inf", "nan") as T. Text nearer zero than T's least
// subnormal reads as zero of its sign, as IEEE conversion rounds it; text
// beyond T's largest finite value is out_of_range (v unchanged).
template <class T>
RealText parse_real(std::string_view text, T& v);
// quote_token (util/quote_token.hpp): how the readers quote input bytes.
using normpack::quote_token;

// Value of a scalar of `type` stored in host order at p, as double (exact).
double load_scalar(ScalarType type, const std::byte* p);
// Stores v converted to `type` at p, host order.
void store_scalar(ScalarType type, std::byte* p, double v);

// Face index lists the readers validate and triangles() reads.
inline bool is_face_index_list(std::string_view element, std::string_view property) {
  return (element == "face" && (property == "vertex_indices" || property == "vertex_index")) ||
         (element == "tristrips" && property == "vertex_indices");
}

// Bytes a PLY header holds only inside comments: a name, keyword or number
// with one of them could not be written back and read as the same text.
inline bool is_control_character(char ch) {
  const auto c = static_cast<unsigned char>(ch);
  return (c < 0x20 && c != '\t') || c == 0x7f;
}

// Finds a property by name; nullptr when absent.
const MeshProperty* find_property(const MeshElement& e, std::string_view name);

// Makes a fresh property with empty columns.
MeshProperty make_scalar(std::string name, ScalarType type);
MeshProperty make_list(std::string name, ScalarType count_type, ScalarType type);

// Checks every column's size against its element's count.
void check_consistent(const Mesh& mesh);

}  // namespace normpack::mesh_detail
