// An application that only encodes and decodes, built against the installed
// package with nothing but <normpack/normpack.hpp>: picks a codec for a
// target error, round-trips a batch within the certified bound, and stores
// the batch in a zstd-compressed .npk and reads it back.
#include <normpack/normpack.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

int main() {
  const auto choice = normpack::fewest_bits_for_error(normpack::kPi / 360, /*table_free_only=*/true);
  if (!choice) return 1;
  const auto codec = normpack::make_codec(choice->spec);

  // A spiral of directions over the whole sphere, and one without a direction.
  std::vector<normpack::Float3> in;
  for (int i = 0; i < 4096; ++i) {
    const double z = 1 - (2 * i + 1) / 4096.0, r = std::sqrt(1 - z * z), a = 2.399963229728653 * i;
    in.push_back({static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)), static_cast<float>(z)});
  }
  in.push_back({0, 0, 0});
  std::vector<std::uint32_t> codes(in.size());
  std::vector<normpack::Float3> out(in.size());
  const auto encoded = codec->encode(in, codes);
  const auto decoded = codec->decode(codes, out);
  if (encoded.invalid_count != 1 || encoded.first_invalid != in.size() - 1 || !decoded.ok()) return 2;
  const double limit = codec->error_bound() + codec->float_allowance();
  double worst = 0;
  for (std::size_t i = 0; i + 1 < in.size(); ++i)
    worst = std::max(worst, normpack::angle_between(normpack::to_vec3(in[i]), normpack::to_vec3(out[i])));
  if (worst > limit) return 3;

  normpack::NpkWriteOptions options;
  options.zstd = true;
  const auto file = normpack::write_npk(*codec, in, options);
  const auto back = normpack::read_npk(file);
  if (back.normals.size() != in.size() || back.invalid.size() != 1) return 4;
  if (std::memcmp(back.normals.data(), out.data(), (in.size() - 1) * sizeof(normpack::Float3)) != 0) return 5;

  std::printf("normpack %s, %s: worst %.5f deg <= %.5f deg, .npk %zu bytes\n", NORMPACK_VERSION_STRING,
              codec->name().c_str(), normpack::degrees(worst), normpack::degrees(limit), file.size());
  return 0;
}
