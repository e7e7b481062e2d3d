// Fuzzes the campaign-file reader behind `summary`, `compare` and
// `campaign --resume` (SPEC §11).
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "fuzz_targets.hpp"

namespace {

// HDF5 reads files by name only, so each input goes through a file, on
// tmpfs when there is one (libFuzzer runs many thousands of inputs).
const std::filesystem::path& scratch_file() {
  static const std::filesystem::path path = [] {
    const std::filesystem::path shm = "/dev/shm";
    const std::filesystem::path dir = std::filesystem::is_directory(shm) ? shm : std::filesystem::temp_directory_path();
    return dir / ("uavgeo-fuzz-campaign-" + std::to_string(getpid()) + ".h5");
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path& path = scratch_file();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  (void)uavgeo::fuzz::check_campaign_file(path);
  std::filesystem::remove(path);
  return 0;
}
