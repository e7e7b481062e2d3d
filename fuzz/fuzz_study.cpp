// Fuzzes the study-file reader (SPEC §16): its own keys, and the overrides
// its factors splice into a base config.
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)uavgeo::fuzz::check_study_input({reinterpret_cast<const char*>(data), size}, UAVGEO_CONFIGS_DIR);
  return 0;
}
