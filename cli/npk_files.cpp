// .npk files as the commands read and report them.
#include "npk_files.hpp"

#include "normpack/frontier.hpp"

#include <cstdio>
#include <new>
#include <span>

#include "exit_codes.hpp"
#include "file_io.hpp"

namespace normpack::cli {

namespace {

// Stored bytes of the normals: CODE (version 1), or every NRML section
// (version 2, which holds the invalid normals too).
std::uint64_t normal_bytes(const NpkInfo& info) {
  if (info.version == 1) return info.sections.empty() ? 0 : info.sections[0].stored_bytes;
  std::uint64_t n = 0;
  for (const NpkSection& s : info.sections)
    if (s.tag == "NRML") n += s.stored_bytes;
  return n;
}

}  // namespace

nlohmann::json sizes_json(const NpkInfo& info, std::size_t input_bytes) {
  nlohmann::json sections = nlohmann::json::array();
  if (info.version == 1) {
    for (const NpkSection& s : info.sections)
      sections.push_back({{"tag", s.tag}, {"offset", s.offset}, {"stored_bytes", s.stored_bytes},
                          {"raw_bytes", s.raw_bytes}, {"zstd", s.zstd}});
  } else {
    // One entry per tag (a file of a billion normals has a thousand NRML
    // sections): the first's offset, the sums, how many, how many zstd.
    for (std::size_t i = 0; i < info.sections.size();) {
      const NpkSection& first = info.sections[i];
      std::uint64_t stored = 0, raw = 0, count = 0, zstd = 0;
      for (; i < info.sections.size() && info.sections[i].tag == first.tag; ++i, ++count) {
        stored += info.sections[i].stored_bytes;
        raw += info.sections[i].raw_bytes;
        zstd += info.sections[i].zstd;
      }
      sections.push_back({{"tag", first.tag}, {"offset", first.offset}, {"stored_bytes", stored}, {"raw_bytes", raw},
                          {"zstd", zstd > 0}, {"count", count}, {"zstd_count", zstd}});
    }
  }
  const double n = static_cast<double>(info.normal_count);
  const std::uint64_t codes_stored = normal_bytes(info);
  nlohmann::json j{{"file_bytes", info.file_bytes},
                   {"sections", sections},
                   {"raw_normals_bytes", 12 * info.normal_count},
                   {"code_bits_per_normal", n > 0 ? 8.0 * static_cast<double>(codes_stored) / n : 0.0}};
  if (input_bytes) j["input_bytes"] = input_bytes;
  return j;
}

std::string describe_sizes(const NpkInfo& info, std::size_t input_bytes) {
  char b[256];
  std::string s;
  std::snprintf(b, sizeof b, "  %-6s %12s %12s\n", "", "stored", "raw");
  s += b;
  // Sections of one tag on one line: a large version-2 file has a chunk
  // section per million normals.
  for (std::size_t i = 0; i < info.sections.size();) {
    const NpkSection& first = info.sections[i];
    std::uint64_t stored = 0, raw = 0;
    std::size_t count = 0, zstd = 0;
    for (; i < info.sections.size() && info.sections[i].tag == first.tag; ++i, ++count) {
      stored += info.sections[i].stored_bytes;
      raw += info.sections[i].raw_bytes;
      zstd += info.sections[i].zstd;
    }
    std::string note = count > 1 ? "  (" + std::to_string(count) + " chunks" : "";
    if (zstd) note += note.empty() ? "  (zstd" : ", " + std::to_string(zstd) + " zstd";
    if (!note.empty()) note += ")";
    std::snprintf(b, sizeof b, "  %-6s %12llu %12llu%s\n", first.tag.c_str(), static_cast<unsigned long long>(stored),
                  static_cast<unsigned long long>(raw), note.c_str());
    s += b;
  }
  const unsigned long long raw = 12 * info.normal_count;
  std::snprintf(b, sizeof b, "  file   %12zu bytes", info.file_bytes);
  s += b;
  if (input_bytes) {
    std::snprintf(b, sizeof b, " (input %zu bytes, %.1f%%)", input_bytes,
                  100.0 * static_cast<double>(info.file_bytes) / static_cast<double>(input_bytes));
    s += b;
  }
  if (info.normal_count) {
    const double code_bytes = static_cast<double>(normal_bytes(info));
    std::snprintf(b, sizeof b, "; normals %.2f bits each, %.1f%% of float32 xyz (%llu bytes)",
                  8.0 * code_bytes / static_cast<double>(info.normal_count),
                  100.0 * code_bytes / static_cast<double>(raw), raw);
    s += b;
  }
  return s + "\n";
}

std::string npk_error_message(const std::string& path, const NpkError& e) {
  std::string m = path + ": " + e.what();
  const std::string ext = extension_of(path);
  if (e.byte_offset() == 0 && (ext == ".ply" || ext == ".off" || ext == ".obj" || ext == ".f32"))
    m += " (a mesh or raw normals: `normpack encode` makes an .npk of it, `normpack verify` round-trips it)";
  return m;
}

namespace {

// The memory a file's header asks for, for the out-of-memory message.
std::string stated_memory(const std::vector<std::uint8_t>& bytes) {
  try {
    NpkReadOptions unlimited;
    unlimited.max_memory = UINT64_MAX;
    const NpkInfo info = inspect_npk(std::as_bytes(std::span(bytes)), unlimited);
    char b[160];
    std::snprintf(b, sizeof b, " (its header states %llu normals; decoding them takes about %.1f MiB)",
                  static_cast<unsigned long long>(info.normal_count),
                  static_cast<double>(info.decode_memory) / (1024.0 * 1024.0));
    return b;
  } catch (const std::exception&) {
    return "";
  }
}

Failure out_of_memory(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  return input_error(path + ": out of memory decoding it" + stated_memory(bytes) +
                     "; a smaller --max-memory refuses such a file before it allocates");
}

}  // namespace

NpkContent read_npk_file(const std::string& path, const std::vector<std::uint8_t>& bytes,
                         const NpkReadOptions& options) {
  try {
    return read_npk(std::as_bytes(std::span(bytes)), options);
  } catch (const NpkError& e) {
    throw input_error(npk_error_message(path, e));
  } catch (const std::bad_alloc&) {
    throw out_of_memory(path, bytes);
  }
}

NpkInfo inspect_npk_file(const std::string& path, const NpkReadOptions& options, bool& bound_checked) {
  const InputFile input(path);
  try {
    const NpkInfo info = inspect_npk(input, options);
    bound_checked = check_npk_bound(info, options).has_value();
    if (info.vectors && info.normal_count == info.invalid_count) bound_checked = false;  // no codes: no codec built
    if (info.vectors && info.normal_count > info.invalid_count) {
      // The vector bounds too: the reader rebuilds the codec (its direction
      // codec and its bins) and compares them with the file's.
      bound_checked = false;
      // Cheap to rebuild: a small codec, or a table-free frontier row.
      const std::optional<CodecChoice> row = best_codec(info.spec.bits, true);
      const bool table_free_row = row && row->spec.name() == info.spec.name();
      if (info.spec.bits <= options.max_bound_build_bits || table_free_row) {
        NpkReader reader(input, options);
        reader.vector_codec();
        bound_checked = true;
      }
    }
    return info;
  } catch (const NpkError& e) {
    throw input_error(npk_error_message(path, e));
  } catch (const std::bad_alloc&) {
    throw input_error(path + ": out of memory inspecting it");
  }
}

std::uint64_t parse_memory_size(const std::string& text) {
  const auto bad = [&] {
    return usage_error("--max-memory " + text + ": not a size (bytes, or a number with K, M or G, e.g. 4G)");
  };
  std::size_t digits = 0;
  while (digits < text.size() && text[digits] >= '0' && text[digits] <= '9') ++digits;
  if (digits == 0 || digits > 18 || text.size() > digits + 1) throw bad();
  std::uint64_t v = std::stoull(text.substr(0, digits));
  unsigned shift = 0;
  if (text.size() > digits) {
    switch (text[digits]) {
      case 'K': case 'k': shift = 10; break;
      case 'M': case 'm': shift = 20; break;
      case 'G': case 'g': shift = 30; break;
      default: throw bad();
    }
  }
  if (v > (UINT64_MAX >> shift)) throw bad();
  return v << shift;
}

void add_max_memory_option(CLI::App* cmd, NpkReadOptions& options) {
  cmd->add_option_function<std::string>(
         "--max-memory", [&options](const std::string& s) { options.max_memory = parse_memory_size(s); },
         "Most memory decoding an .npk may take, in bytes or with K, M, G (default 2G): a file that states more "
         "(e.g. a small file declaring billions of normals) is refused before anything is allocated")
      ->type_name("SIZE");
}

}  // namespace normpack::cli
