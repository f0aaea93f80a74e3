// normpack info FILE: what an .npk file holds (codec, certified bound, counts,
// sections and sizes), from its header and section table; decodes nothing,
// but checks the stated bound against the codec's.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "exit_codes.hpp"
#include "file_io.hpp"
#include "json_output.hpp"
#include "vector_files.hpp"
#include "npk_files.hpp"

namespace normpack::cli {

void setup_info(CLI::App* cmd) {
  cmd->footer("Checks the header, every section checksum, the memory decoding would take (--max-memory) and the "
              "stated bound against the codec's certified one (the compiled frontier tables, or the codec rebuilt "
              "up to 20 bits; above, the bound is said to be unchecked); "
              "`normpack verify FILE.npk` decodes it fully.\n"
              "Exit codes: 0 done, 1 usage, 2 bad input.");
  static std::vector<std::string> files;
  static bool json = false;
  cmd->add_option("files", files, "The .npk files")->required();
  cmd->add_flag("--json", json, "One JSON object per file (an array) on stdout");
  static NpkReadOptions read;
  // A codec the compiled tables lack is rebuilt to check its bound only up
  // to 20 bits (about a second at most): above, certifying it costs what
  // encoding did, seconds to a minute, and a table codec its whole table.
  read.max_bound_build_bits = 20;
  add_max_memory_option(cmd, read);
  cmd->callback([] {
    nlohmann::json all = nlohmann::json::array();
    for (const std::string& f : files) {
      bool checked = false;
      const NpkInfo info = inspect_npk_file(f, read, checked);
      const std::string codec = info.spec.name();
      if (json) {
        char fp[24];
        std::snprintf(fp, sizeof fp, "%016llx", static_cast<unsigned long long>(info.base_fingerprint));
        all.push_back({{"file", f},
                       {"format_version", info.version},
                       {"codec", codec},
                       {"method", info.spec.method},
                       {"base", info.spec.base},
                       {"bits", info.spec.bits},
                       {"base_fingerprint", fp},
                       {"eps_max_deg", degrees(info.error_bound)},
                       {"eps_max_rad", info.error_bound},
                       {"bound_checked", checked},
                       {"normals", info.normal_count},
                       {"invalid_normals", info.invalid_count},
                       {"mesh_section", info.has_mesh},
                       {"normals_computed", info.normals_computed},
                       {"decode_memory_bytes", info.decode_memory},
                       {"stream_memory_bytes", info.stream_memory},
                       {"chunk_normals", info.chunk_normals},
                       {"sizes", sizes_json(info, 0)}});
        if (info.vectors) {
          // A vector file: its codec, its bits per vector, and its bounds.
          nlohmann::json& j = all.back();
          j["codec"] = info.vectors->name();
          j["direction_codec"] = codec;
          j["bits"] = info.spec.bits + info.vectors->magnitude_bits;
          j["direction_bits"] = info.spec.bits;
          j["magnitude_bits"] = info.vectors->magnitude_bits;
          j["magnitude_scale"] = info.vectors->scale == MagnitudeScale::logarithmic ? "logarithmic" : "linear";
          j["magnitude_range"] = {info.vectors->min_magnitude, info.vectors->max_magnitude};
          j["vectors"] = info.normal_count;
          j["invalid_vectors"] = info.invalid_count;
          j.update(vector_bounds_json(info.vector_bounds));
        }
        continue;
      }
      if (info.vectors) {
        std::printf("%s: normpack file of vectors, format version %u\n", f.c_str(), static_cast<unsigned>(info.version));
        std::printf("  codec %s, %u bits a vector (direction %u, magnitude %u)\n", info.vectors->name().c_str(),
                    info.spec.bits + info.vectors->magnitude_bits, info.spec.bits, info.vectors->magnitude_bits);
        std::printf("  %s bounds: %s\n", checked ? "certified" : "stated",
                    describe_vector_bounds(info.vector_bounds).c_str());
        std::printf("  %llu vectors, %llu NaN or infinite (stored as they were)\n",
                    static_cast<unsigned long long>(info.normal_count),
                    static_cast<unsigned long long>(info.invalid_count));
        std::fputs(describe_sizes(info, 0).c_str(), stdout);
        continue;
      }
      std::printf("%s: normpack file, format version %u\n", f.c_str(), static_cast<unsigned>(info.version));
      if (checked)
        std::printf("  codec %s, certified bound %.6f degrees (%.3e rad)\n", codec.c_str(),
                    degrees(info.error_bound), info.error_bound);
      else
        std::printf("  codec %s, stated bound %.6f degrees (%.3e rad), not checked here: certifying a %u-bit "
                    "codec rebuilds it (`normpack verify` does)\n",
                    codec.c_str(), degrees(info.error_bound), info.error_bound, info.spec.bits);
      std::printf("  %llu normals, %llu without a direction (stored as they were)\n",
                  static_cast<unsigned long long>(info.normal_count),
                  static_cast<unsigned long long>(info.invalid_count));
      std::printf("  %s\n", info.has_mesh ? (info.normals_computed
                                                 ? "mesh section: yes (normals computed at encode time, appended on decode)"
                                                 : "mesh section: yes")
                                          : "mesh section: no (normals only)");
      std::fputs(describe_sizes(info, 0).c_str(), stdout);
    }
    if (json) print_json(all);
  });
}

}  // namespace normpack::cli
