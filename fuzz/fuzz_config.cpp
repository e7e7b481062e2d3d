// Fuzzes the mission-config loader and the `--set` parser (SPEC §9).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)uavgeo::fuzz::check_config_input({reinterpret_cast<const char*>(data), size});
  return 0;
}
