// normpack: unit vectors to b-bit codes with a certified maximum angular
// error, and back. Everything an application needs, in one include:
//   codec.hpp      codecs by name (make_codec), encode and decode, one vector or batches
//   frontier.hpp   the codec with the smallest certified bound for a budget or a target error
//   mesh.hpp       meshes in and out (PLY, OBJ, OFF) and their vertex normals
//   container.hpp  the .npk file format
//   version.hpp    the library's version
// The research API (base polyhedra, refinement, certificates, coverings) is
// under normpack/research/ and is not needed to encode or decode.
#pragma once

#include "normpack/codec.hpp"
#include "normpack/container.hpp"
#include "normpack/frontier.hpp"
#include "normpack/gpu.hpp"
#include "normpack/mesh.hpp"
#include "normpack/vec3.hpp"
#include "normpack/vector_codec.hpp"
#include "normpack/version.hpp"
