// Builds a codec through the installed package and round-trips one normal.
#include <cstdio>

#include <normpack/codec.hpp>

int main() {
  const auto codec = normpack::make_codec({"subdivision", "icosahedron", 12});
  const auto code = codec->encode(normpack::Float3{0.0f, 0.6f, 0.8f});
  if (!code) return 1;
  const auto back = codec->decode(*code);
  if (!back) return 1;
  const double err = normpack::angle_between(normpack::to_vec3(*back), {0.0, 0.6, 0.8});
  std::printf("code %u, error %.4f deg, bound %.4f deg\n", *code, normpack::degrees(err),
              normpack::degrees(codec->error_bound()));
  return err <= codec->error_bound() + codec->float_allowance() ? 0 : 1;
}
