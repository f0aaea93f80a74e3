// The inputs of the file commands: meshes and raw normals.
#include "input_files.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "exit_codes.hpp"
#include "file_io.hpp"

namespace normpack::cli {

LoadedInput load_input(const std::string& path, NormalWeighting weighting, Progress& progress, bool copy_normals) {
  LoadedInput in;
  in.path = path;
  if (extension_of(path) == ".f32") {
    progress.stage("reading " + path);
    const auto bytes = read_file(path);
    in.file_bytes = bytes.size();
    if (bytes.size() % 12 != 0)
      throw input_error(path + ": " + std::to_string(bytes.size()) + " bytes is not a whole number of 12-byte normals" +
                        " (a partial normal starts at byte " + std::to_string(bytes.size() / 12 * 12) + ")");
    in.raw = true;
    in.normals.resize(bytes.size() / 12);
    if (!bytes.empty()) std::memcpy(in.normals.data(), bytes.data(), bytes.size());
    return in;
  }
  progress.stage("reading " + path);
  std::error_code ec;
  in.file_bytes = static_cast<std::size_t>(std::filesystem::file_size(path, ec));
  try {
    in.mesh = read_mesh(path);
  } catch (const MeshError& e) {
    throw input_error(e.what());
  } catch (const std::runtime_error& e) {
    throw input_error(e.what());
  }
  if (in.mesh->has_normals()) {
    if (copy_normals) {
      in.normals = in.mesh->normals();
    } else {
      in.raw_count = in.mesh->normal_element()->count;  // invalid ones: the caller counts them on encoding
    }
  } else {
    // Say so rather than write a file that would not decode.
    if (const std::string why = in.mesh->unusable_normals(); !why.empty()) throw input_error(path + ": " + why);
    if (!in.mesh->find("vertex") || in.mesh->vertex_count() == 0)
      throw input_error(path + ": the mesh has no vertices");
    progress.stage("computing vertex normals");
    VertexNormals vn;
    try {
      vn = compute_vertex_normals(*in.mesh, weighting);
    } catch (const std::invalid_argument& e) {
      throw input_error(path + ": " + e.what());
    }
    in.normals = std::move(vn.normals);
    in.computed = true;
    in.degenerate_faces = vn.degenerate_faces;
    in.zero_normals = vn.zero_normal_count();
  }
  return in;
}

namespace {
std::size_t face_count(const Mesh& m) {
  const MeshElement* f = m.find("face");
  return f ? f->count : 0;
}
std::size_t invalid_in(const LoadedInput& in) {
  if (in.raw_invalid) return *in.raw_invalid;
  return static_cast<std::size_t>(
      std::count_if(in.normals.begin(), in.normals.end(), [](Float3 n) { return !unit_direction(to_vec3(n)); }));
}
std::size_t count_of(const LoadedInput& in) { return in.raw_count.value_or(in.normals.size()); }
}  // namespace

std::string describe_input(const LoadedInput& in, NormalWeighting weighting) {
  std::string s = in.path + ": ";
  if (in.raw) {
    s += std::to_string(count_of(in)) + " raw normals";
  } else {
    s += std::to_string(in.mesh->vertex_count()) + " vertices, " + std::to_string(face_count(*in.mesh)) + " faces; ";
    if (in.computed) {
      s += std::string("no normals in the file: computed ") +
           (weighting == NormalWeighting::angle ? "angle-weighted" : "area-weighted") + " vertex normals, " +
           std::to_string(in.degenerate_faces) + " degenerate face(s) skipped";
    } else {
      s += std::to_string(count_of(in)) + " normals from the file";
    }
  }
  const std::size_t bad = invalid_in(in);
  if (bad)
    s += "; " + std::to_string(bad) + " normal(s) without a direction (zero, NaN or infinite), kept as they are";
  return s;
}

nlohmann::json input_json(const LoadedInput& in, NormalWeighting weighting) {
  nlohmann::json j{{"path", in.path},
                   {"bytes", in.file_bytes},
                   {"kind", in.raw ? "raw" : "mesh"},
                   {"normals", count_of(in)},
                   {"invalid_normals", invalid_in(in)}};
  if (!in.raw) {
    j["vertices"] = in.mesh->vertex_count();
    j["faces"] = face_count(*in.mesh);
    j["not_kept"] = in.mesh->not_kept;
    j["normals_computed"] = in.computed;
    if (in.computed) {
      j["weighting"] = weighting == NormalWeighting::angle ? "angle" : "area";
      j["degenerate_faces_skipped"] = in.degenerate_faces;
      j["zero_normal_vertices"] = in.zero_normals;
    }
  }
  return j;
}

std::string describe_not_kept(const LoadedInput& in) {
  if (!in.mesh || in.mesh->not_kept.empty()) return {};
  std::string s = "warning: " + in.path + ": read past, not kept in the output: ";
  for (std::size_t i = 0; i < in.mesh->not_kept.size(); ++i) s += (i ? "; " : "") + in.mesh->not_kept[i];
  return s;
}

std::vector<std::byte> encode_input(const LoadedInput& in, const Codec& codec, bool normals_only,
                                    const NpkWriteOptions& options) {
  if (in.raw) return write_npk(codec, in.normals, options);
  if (in.computed) return write_npk(codec, *in.mesh, in.normals, !normals_only, options);
  return write_npk(codec, *in.mesh, {}, !normals_only, options);
}

NpkInfo encode_input(const LoadedInput& in, const Codec& codec, bool normals_only, NpkSink& sink,
                     const NpkWriteOptions& options) {
  if (in.raw) {
    const std::vector<std::byte> bytes = write_npk(codec, in.normals, options);
    sink.append(bytes);
    NpkReadOptions unlimited;  // the file just written: its sizes, not a limit
    unlimited.max_memory = UINT64_MAX;
    return inspect_npk(bytes, unlimited);
  }
  return write_npk(codec, *in.mesh, in.computed ? std::span<const Float3>(in.normals) : std::span<const Float3>{},
                   !normals_only, sink, options);
}

}  // namespace normpack::cli
