// Picks the codec for a target error in degrees, as
// `normpack encode --max-error DEG` does.
//
//   example_pick_codec_by_error [DEG]     (default 0.6)
//
// fewest_bits_for_error looks the target up in the frontier, a compiled
// table of certified bounds, and names the codec with the fewest bits whose
// certified bound is at most the target (among the table-free codecs too,
// for a decoder that keeps no table). make_codec then builds it. Exits 1 if
// the codec built does not meet the target, or if one bit fewer would
// have.
#include <cstdio>
#include <cstdlib>

#include <normpack/normpack.hpp>

namespace {

bool pick(double target_deg, bool table_free) {
  const auto choice = normpack::fewest_bits_for_error(normpack::radians(target_deg), table_free);
  if (!choice) {
    std::printf("no codec of up to %u bits reaches %g degrees\n", normpack::kFrontierMaxBits, target_deg);
    return false;
  }
  const auto codec = normpack::make_codec(choice->spec);
  std::printf("%-10s %s: %u bits, certified bound %.6f degrees\n", table_free ? "table-free" : "any",
              codec->name().c_str(), codec->bits(), normpack::degrees(codec->error_bound()));
  // The codec built meets the target, and the best codec of one bit fewer
  // does not.
  const auto fewer = normpack::best_codec(choice->spec.bits - 1, table_free);
  return normpack::degrees(codec->error_bound()) <= target_deg &&
         (!fewer || normpack::degrees(fewer->error_bound) > target_deg);
}

}  // namespace

int main(int argc, char** argv) {
  const double target_deg = argc > 1 ? std::atof(argv[1]) : 0.6;
  std::printf("target %g degrees\n", target_deg);
  const bool ok = pick(target_deg, false) && pick(target_deg, true);
  return ok ? 0 : 1;
}
