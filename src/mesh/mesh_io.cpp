// Mesh file input and output: format choice and file access.
#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <system_error>

#include "mesh/mesh_internal.hpp"
#include "util/file_read.hpp"
#include "util/safe_write.hpp"

namespace normpack {
namespace {

std::string lower_extension(std::string_view name) {
  std::string ext = std::filesystem::path(std::string(name)).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool looks_like_off(std::string_view b) {
  std::size_t i = 0;
  for (;;) {
    while (i < b.size() && std::isspace(static_cast<unsigned char>(b[i]))) ++i;
    if (i < b.size() && b[i] == '#') {
      while (i < b.size() && b[i] != '\n') ++i;
      continue;
    }
    break;
  }
  std::size_t j = i;
  while (j < b.size() && !std::isspace(static_cast<unsigned char>(b[j])) && b[j] != '#') ++j;
  const std::string_view w = b.substr(i, j - i);
  if (!w.ends_with("OFF")) return false;
  return std::all_of(w.begin(), w.end() - 3, [](char c) { return std::string_view("STCN4n").find(c) != std::string_view::npos; });
}

MeshFormat detect(std::string_view bytes, std::string_view name) {
  if (bytes.starts_with("ply\n") || bytes.starts_with("ply\r\n")) return MeshFormat::ply;
  if (looks_like_off(bytes)) return MeshFormat::off;
  const std::string ext = lower_extension(name);
  if (ext == ".ply") return MeshFormat::ply;
  if (ext == ".off") return MeshFormat::off;
  if (ext == ".obj") return MeshFormat::obj;
  mesh_detail::fail(name, "unknown mesh format: no PLY or OFF magic, and the extension '" + ext +
                              "' is not .ply, .off or .obj");
}

}  // namespace

Mesh read_mesh_from_memory(std::string_view bytes, std::string_view name, MeshFormat format) {
  if (format == MeshFormat::automatic) format = detect(bytes, name);
  switch (format) {
    case MeshFormat::ply: return mesh_detail::read_ply(bytes, name);
    case MeshFormat::off: return mesh_detail::read_off(bytes, name);
    case MeshFormat::obj: return mesh_detail::read_obj(bytes, name);
    case MeshFormat::automatic: break;
  }
  mesh_detail::fail(name, "no format");
}

Mesh read_mesh(const std::filesystem::path& path, MeshFormat format) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found)
    throw std::runtime_error("cannot read " + path.string() + ": no such file");
  if (ec) throw std::runtime_error("cannot read " + path.string() + ": " + ec.message());
  if (!std::filesystem::is_regular_file(status)) {
    throw std::runtime_error("cannot read " + path.string() + ": not a regular file");
  }
  const std::vector<std::uint8_t> bytes = read_whole_file(path.string());
  return read_mesh_from_memory(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                               path.string(), format);
}

void write_mesh(const Mesh& mesh, const std::filesystem::path& path, std::optional<PlyEncoding> encoding) {
  const std::string ext = lower_extension(path.string());
  std::ostringstream out;
  if (ext == ".ply") {
    write_ply(mesh, out, encoding.value_or(mesh.ply_encoding));
  } else if (ext == ".obj") {
    write_obj(mesh, out);
  } else {
    throw std::invalid_argument("cannot write " + path.string() + ": extension '" + ext + "' is not .ply or .obj");
  }
  const std::string s = std::move(out).str();
  util::write_file_replacing(path.string(), s.data(), s.size());
}

}  // namespace normpack
