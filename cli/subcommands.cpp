// The subcommand table. Adding a subcommand: write its setup function in a
// cmd_*.cpp of its own, declare it here and give it a row below.
#include "subcommands.hpp"

namespace normpack::cli {

// Each defined in the cmd_*.cpp named after it (encode and decode: cmd_codec.cpp).
void setup_polyhedra(CLI::App* cmd);
void setup_bound(CLI::App* cmd);
void setup_table1(CLI::App* cmd);
void setup_encode(CLI::App* cmd);
void setup_decode(CLI::App* cmd);
void setup_info(CLI::App* cmd);
void setup_verify(CLI::App* cmd);
void setup_table2(CLI::App* cmd);
void setup_covering(CLI::App* cmd);
void setup_methods(CLI::App* cmd);
void setup_table3(CLI::App* cmd);
void setup_best(CLI::App* cmd);
void setup_frontier(CLI::App* cmd);
void setup_bench(CLI::App* cmd);
void setup_render(CLI::App* cmd);
void setup_view(CLI::App* cmd);

namespace {

// The order is that of `normpack --help`.
constexpr Subcommand kSubcommands[] = {
    {"polyhedra", "List the base polyhedra: faces, vertices, bound, the paper's criteria", setup_polyhedra},
    {"bound", "Certified bound of a base polyhedron, method and bit budget", setup_bound},
    {"table1", "Recompute the paper's Table 1 (base polyhedra) beside its figures", setup_table1},
    {"encode",
     "Compress a mesh's normals (.ply .off .obj) or raw normals (.f32) into an .npk file; "
     "or, with a .u32 output, raw normals to raw codes",
     setup_encode},
    {"decode", "Decode an .npk file to a mesh (.ply .obj) or raw normals (.f32); or raw codes (.u32) to .f32",
     setup_decode},
    {"info", "Show what an .npk file holds: codec, certified bound, counts and sizes", setup_info},
    {"verify", "Round-trip meshes or raw normals in memory and check the result; or check .npk files decode",
     setup_verify},
    {"table2", "The paper's Table 2: compression and decompression time, max and mean error on meshes", setup_table2},
    {"covering",
     "Search for N points covering the sphere with a small radius (a base polyhedron); print its radius beside "
     "Fejes Toth's bound",
     setup_covering},
    {"methods", "List the codec methods (for --method)", setup_methods},
    {"table3", "Recompute the paper's Table 3 (other methods) and measure each method's own encoder", setup_table3},
    {"best", "The codec with the smallest certified bound at a bit budget", setup_best},
    {"frontier",
     "For every bit budget: normpack's best certified bound (table-free and table), Fejes Toth's floor, and the "
     "bounds of spherical Fibonacci, precise octahedral and octahedral codes",
     setup_frontier},
    {"bench", "Encode/decode throughput (M normals/s) of every codec at one budget, beside meshoptimizer and Draco",
     setup_bench},
    {"render", "The paper's Figure 1 for a mesh: shaded with its own and each codec's shader-decoded normals, with angle maps (PNG)", setup_render},
    {"view", "A self-contained HTML page drawing a mesh or .npk with WebGL 2, normals decoded in the vertex shader", setup_view},
};

}  // namespace

std::span<const Subcommand> subcommands() { return kSubcommands; }

void add_subcommands(CLI::App& app) {
  for (const Subcommand& s : kSubcommands) s.setup(app.add_subcommand(s.name, s.summary));
}

}  // namespace normpack::cli
