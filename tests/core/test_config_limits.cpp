// Issue #11: a config file is capped in size, and must be a regular file,
// before any of it is parsed.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/config_test_support.hpp"
#include "uavgeo/core/config_yaml.hpp"

namespace uavgeo {
namespace {

// ---------------------------------------------------------------------------
// The file itself: a size cap and regular files only, before parsing.

using ConfigFile = ScratchDirectory;

TEST_F(ConfigFile, AtTheSizeCapIsReadAndBeyondItRefused) {
  std::string at_cap = kMinimal + "# ";
  at_cap += std::string(kMaxConfigBytes - at_cap.size() - 1, 'x') + "\n";
  ASSERT_EQ(at_cap.size(), kMaxConfigBytes);
  EXPECT_TRUE(load_mission_config(write("at_cap.yaml", at_cap).string()).ok());
  const fs::path beyond = write("beyond.yaml", at_cap + "\n");
  EXPECT_TRUE(has_single_error(load_mission_config(beyond.string()), beyond.string(), 0, 0, "",
                               "holds more than 1048576 bytes (1 MiB)"));
  EXPECT_TRUE(has_single_error(parse(at_cap + "\n"), "test.yaml", 0, 0, "", "holds more than 1048576 bytes"));
}

TEST_F(ConfigFile, A60MegabyteFileIsRefusedAtOnce) {
  const fs::path big = dir_ / "big.yaml";
  {
    std::ofstream out(big, std::ios::binary);
    const std::string line = "  - {position: [1, 2], sensors: [aoa]}\n";
    out << "uavs:\n";
    for (std::size_t written = 0; written < 60u << 20; written += line.size()) out << line;
  }
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(has_single_error(load_mission_config(big.string()), big.string(), 0, 0, "", "holds more than"));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
}

TEST_F(ConfigFile, DevZeroIsRefusedWithoutBeingRead) {
  EXPECT_TRUE(has_single_error(load_mission_config("/dev/zero"), "/dev/zero", 0, 0, "", "is not a regular file"));
}

TEST_F(ConfigFile, AFifoWithoutAWriterIsRefusedWithoutWaiting) {
  const fs::path fifo = dir_ / "config.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_TRUE(has_single_error(load_mission_config(fifo.string()), fifo.string(), 0, 0, "", "is not a regular file"));
}

TEST_F(ConfigFile, ASymlinkToAConfigIsRead) {
  const fs::path target = write("target.yaml", kMinimal);
  const fs::path link = dir_ / "link.yaml";
  fs::create_symlink(target, link);
  EXPECT_TRUE(load_mission_config(link.string()).ok());
}

// ---------------------------------------------------------------------------
// `uavgeo validate`.

TEST_F(CommandTest, ValidateRefusesAnOversizedOrEndlessConfigWithStatusTwo) {
  const fs::path fifo = dir_ / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& path : {std::string("/dev/zero"), fifo.string()}) {
    const CommandResult result = run({"validate", path});
    EXPECT_EQ(result.status, 2) << path;
    EXPECT_EQ(result.err, path + ": error: is not a regular file (a device, pipe or socket): give a config file\n");
  }
}

}  // namespace
}  // namespace uavgeo
