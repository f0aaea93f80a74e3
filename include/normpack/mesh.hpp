// Meshes: a lossless PLY-like model, readers (PLY, OFF, OBJ), writers (PLY,
// OBJ) and vertex normals for meshes that have none.
//
// The model keeps everything a PLY file says, in its original types, so that
// `read_mesh` then `write_ply` with the same encoding gives back the input
// value for value (and byte for byte when the input was written in the
// canonical layout described in docs/meshes.md). Only the normals change, and
// only through `Mesh::set_normals`.
//
// Thread safety: every function here is reentrant. A Mesh is a plain value:
// its const members may be called from any number of threads at once; a
// non-const member needs exclusive access.
//
// Errors: malformed input of any kind throws MeshError (a
// std::invalid_argument) naming the file, the line (text formats) or byte
// offset (binary PLY), and what was wrong. Readers never allocate more than a
// small multiple of the input size, whatever a header claims. Files that
// cannot be opened or written throw std::runtime_error.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "normpack/vec3.hpp"

namespace normpack {

// Malformed mesh input. what() reads "FILE:LINE: WHAT" for text input and
// "FILE: byte OFFSET: WHAT" for binary input ("FILE: WHAT" when neither
// applies); the parts are also available on their own.
class MeshError : public std::invalid_argument {
 public:
  MeshError(std::string file, std::size_t line, std::optional<std::size_t> byte_offset,
            std::string what);
  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }  // 1-based; 0 when not a text position
  std::optional<std::size_t> byte_offset() const { return offset_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  std::size_t line_ = 0;
  std::optional<std::size_t> offset_;
  std::string reason_;
};

// PLY scalar types. Values are stored in their own type, host byte order.
enum class ScalarType : std::uint8_t { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

std::size_t size_of(ScalarType type);
bool is_integer(ScalarType type);
// The classic PLY spelling: "char", "uchar", "short", "ushort", "int",
// "uint", "float", "double".
std::string_view type_name(ScalarType type);
// Parses both PLY spellings ("uchar" and "uint8", "float" and "float32", ...).
std::optional<ScalarType> parse_scalar_type(std::string_view name);

// One property of an element: a scalar column, or a list column (each row a
// variable number of items of `type`, preceded in the file by a count of
// `count_type`).
struct MeshProperty {
  std::string name;
  ScalarType type = ScalarType::float32;  // value type; item type for lists
  bool is_list = false;
  ScalarType count_type = ScalarType::uint8;  // lists only
  // The spelling used in the header ("float" or "float32"); empty means
  // type_name(). Kept so that a header is written back as it was read.
  std::string type_spelling, count_spelling;

  // Storage. Scalars: `data` holds rows * size_of(type) bytes. Lists:
  // `offsets` has rows + 1 entries, row r's items are items
  // [offsets[r], offsets[r+1]) of `data`, each size_of(type) bytes.
  std::vector<std::byte> data;
  std::vector<std::uint64_t> offsets;

  std::size_t rows() const;
  // Scalar value of row r as double (exact for every type). O(1).
  double value(std::size_t r) const;
  // Stores v in row r, converted to `type` (rounded for float32, truncated
  // toward zero for integers). O(1).
  void set_value(std::size_t r, double v);
  std::size_t list_size(std::size_t r) const;
  // Item k of list row r, as double (exact). O(1).
  double item(std::size_t r, std::size_t k) const;
};

struct MeshElement {
  std::string name;
  std::size_t count = 0;
  std::vector<MeshProperty> properties;
  // Text layout seen in an ascii PLY: a separator after each row's last value.
  bool ascii_trailing_space = false;

  MeshProperty* find(std::string_view property);
  const MeshProperty* find(std::string_view property) const;
};

// A "comment" or "obj_info" header line, at its place: it stood after
// `element` element lines and, within the last of those, after `property`
// property lines. `text` is everything after the keyword, spacing included.
struct MeshComment {
  std::string keyword = "comment";
  std::string text;
  std::size_t element = 0;
  std::size_t property = 0;
};

enum class MeshFormat : std::uint8_t { automatic, ply, off, obj };
enum class PlyEncoding : std::uint8_t { ascii, binary_little_endian, binary_big_endian };

// Triangles of a mesh's faces (see Mesh::triangles).
struct MeshTriangles {
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::array<std::uint32_t, 3>> vertices;
  // Per-corner normal indices, parallel to `vertices`, when normals are
  // stored per corner (OBJ `f v//vn`); kNone for a corner without one. Empty
  // when normals are per vertex (or absent).
  std::vector<std::array<std::uint32_t, 3>> normals;
  std::size_t polygons_fanned = 0;  // faces with more than 3 corners, fanned from corner 0
  std::size_t strip_triangles = 0;  // triangles that came from `tristrips`
  std::size_t faces_dropped = 0;    // faces with fewer than 3 corners
};

// Elements "vertex" (x y z, and whatever else), "face" (list vertex_indices
// or vertex_index), "tristrips" (list vertex_indices, -1 restarts), and for
// OBJ input "normal" (nx ny nz), "texcoord" (u v) and face lists
// normal_indices and texcoord_indices (-1: none). Readers guarantee that
// every face and strip index is an integer in range, that x y z are finite,
// and that every column has the right size.
struct Mesh {
  std::string source_name;  // file name given to the reader, for messages
  MeshFormat source_format = MeshFormat::ply;
  PlyEncoding ply_encoding = PlyEncoding::ascii;  // of a PLY source; ascii otherwise
  std::string ply_version = "1.0";
  std::string line_ending = "\n";  // of a PLY header and ascii data: "\n" or "\r\n"
  std::vector<MeshComment> comments;
  std::vector<MeshElement> elements;
  // What the reader read past: OBJ statements the mesh has no element for
  // (groups, objects, materials, smoothing groups, l, p, ...), a v or vt w
  // other than its default, values past the ones kept. One entry per kind,
  // in file order, naming its count of lines and the first, e.g. "'g'
  // lines (3 lines, the first on line 2)". Empty for PLY and OFF input, whose every value is kept.
  // Not written by the writers, nor stored in .npk.
  std::vector<std::string> not_kept;

  MeshElement* find(std::string_view element);
  const MeshElement* find(std::string_view element) const;

  // Rows of element "vertex" (0 if none). O(elements).
  std::size_t vertex_count() const;
  // x y z of every vertex, exact. O(V). Throws std::invalid_argument when the
  // mesh has no vertex x, y and z.
  std::vector<Vec3> positions() const;

  // Normals live in scalar nx ny nz of a floating type on "vertex" (one per
  // vertex), or else on element "normal" (OBJ `vn`, indexed per corner).
  bool has_normals() const;
  // The element holding them, or nullptr.
  const MeshElement* normal_element() const;
  // Why "vertex" properties named nx, ny or nz hold no normals when
  // has_normals() is false: "vertex normals must be scalar nx, ny and nz of
  // type float or double; this mesh has nx uchar, ny uchar, nz uchar". Such
  // properties can be neither coded nor kept beside computed normals. Empty
  // when the mesh has normals or no such property. O(properties).
  std::string unusable_normals() const;
  // The normals, rounded to float. O(count). Empty when there are none.
  std::vector<Float3> normals() const;
  // Replaces the normals: `normals.size()` must equal the normal element's
  // count, or the vertex count when there are none yet (nx ny nz float32 are
  // then appended to "vertex"). Values go into the existing properties in
  // their existing type. Throws std::invalid_argument on a count mismatch or
  // a mesh without vertices. O(count).
  void set_normals(std::span<const Float3> normals);

  // Faces as triangles: polygons fanned (v0, vi, vi+1), tristrips converted
  // with alternating winding, faces with fewer than 3 corners dropped, each
  // counted. Degenerate triangles are kept. O(corners).
  MeshTriangles triangles() const;
};

// ---- reading ---------------------------------------------------------------

// Reads a mesh file. The format is found from the content (PLY magic "ply",
// OFF keywords) and else from the extension (.ply, .off, .obj), unless given.
// PLY: ascii, binary_little_endian, binary_big_endian, any elements and
// properties. OFF: OFF, COFF, NOFF, STOFF and combinations, '#' comments,
// polygons of any size, optional face colours. OBJ (tinyobjloader): v (with
// optional colours), vt, vn, f with per-corner indices; polygons up to 255
// corners. Time and memory O(file size). Throws MeshError on bad content,
// std::runtime_error when the file cannot be read.
Mesh read_mesh(const std::filesystem::path& path, MeshFormat format = MeshFormat::automatic);

// The same from bytes in memory; `name` is used for the format choice (its
// extension) and for messages.
Mesh read_mesh_from_memory(std::string_view bytes, std::string_view name,
                           MeshFormat format = MeshFormat::automatic);

// ---- writing ---------------------------------------------------------------

// Writes every element, property, comment and the ply version, in order.
// Ascii numbers: integers in decimal, floats as the shortest text that reads
// back to the same value, in printf "%g" style ("0.5", "1e-05"). A comment
// text that does not start with a space or tab gets one after its keyword.
// Throws std::invalid_argument for an inconsistent mesh (a column of the
// wrong size) and for one that would not read back as itself (a name that is
// not one printable word, duplicate names, a type spelling of another type, a
// comment with a line break: docs/meshes.md lists them). O(size).
void write_ply(const Mesh& mesh, std::ostream& out, PlyEncoding encoding);
std::string write_ply_to_string(const Mesh& mesh, PlyEncoding encoding);

// Writes v (with colours red green blue when "vertex" has them), vt
// (texcoord u v), vn and f. Normals on "vertex" give `f a//a`; an OBJ-style
// "normal" element gives each corner's normal index. Faces keep their
// polygons; tristrips are written as triangles. Comments become '#' lines.
// Other elements and properties are not written (OBJ cannot hold them),
// list-typed u v included. Throws std::invalid_argument, writing nothing,
// when vertex x, y or z is missing or a list (an OBJ vertex is one point).
void write_obj(const Mesh& mesh, std::ostream& out);

// What write_obj leaves out of `mesh`, as "element" or "element.property"
// names, in the mesh's order: empty when the OBJ holds every element and
// property. So that a caller can say what an OBJ loses. O(properties).
std::vector<std::string> obj_omissions(const Mesh& mesh);

// Writes by extension: .ply (in `encoding`, default the mesh's own
// ply_encoding) or .obj. Throws std::invalid_argument for another extension,
// std::runtime_error when the file cannot be written. The file is replaced
// atomically: written to an exclusive temporary file beside it, fsync'd and
// renamed into place (an existing file's mode kept, a symlink at `path`
// replaced rather than followed), so a reader never sees part of it.
void write_mesh(const Mesh& mesh, const std::filesystem::path& path,
                std::optional<PlyEncoding> encoding = std::nullopt);

// ---- vertex normals --------------------------------------------------------

enum class NormalWeighting : std::uint8_t {
  area,   // sum of the unnormalised face cross products (area-weighted)
  angle,  // unit face normals weighted by the corner angle (Thürmer & Wüthrich 1998)
};

struct VertexNormals {
  std::vector<Float3> normals;  // one per vertex: unit length, or (0, 0, 0)
  std::size_t degenerate_faces = 0;  // repeated indices or zero (or non-finite) area: skipped
  // Vertices left with a zero normal: used by no non-degenerate face, or
  // whose face normals cancel. Ascending.
  std::vector<std::size_t> zero_normal_vertices;
  std::size_t zero_normal_count() const { return zero_normal_vertices.size(); }
};

// Normals from positions and triangles. Every index must be below
// positions.size() (std::invalid_argument otherwise). O(V + F).
VertexNormals compute_vertex_normals(std::span<const Vec3> positions,
                                     std::span<const std::array<std::uint32_t, 3>> triangles,
                                     NormalWeighting weighting = NormalWeighting::area);
// The same for a mesh's positions() and triangles().
VertexNormals compute_vertex_normals(const Mesh& mesh,
                                     NormalWeighting weighting = NormalWeighting::area);

}  // namespace normpack
