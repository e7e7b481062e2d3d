// What the config tests share: small configs, diagnostics checked by
// position and key, a scratch directory, and the executable run end to end.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "uavgeo/config/config_yaml.hpp"

namespace uavgeo {

namespace fs = std::filesystem;

// Three lines of UAVs: two AOA sensors, the fewest an instantaneous FIM
// accepts.
inline constexpr std::string_view kUavs =
    "uavs:\n"
    "  - {position: [0, 0], sensors: [aoa]}\n"
    "  - {position: [1000, 0], sensors: [aoa]}\n";
// The smallest valid config; a line appended to it is line 6.
inline const std::string kMinimal = std::string(kUavs) +
                                    "emitters:\n"
                                    "  - {position: [5000, 5000]}\n";

inline ConfigLoadResult parse(std::string_view text, const std::vector<std::string>& overrides = {}) {
  return parse_mission_config(text, "test.yaml", overrides);
}

inline std::string all_errors(const ConfigLoadResult& result) {
  std::string out;
  for (const ConfigDiagnostic& d : result.errors) out += d.format() + "\n";
  return out;
}

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline MissionConfig parse_ok(std::string_view text, const std::vector<std::string>& overrides = {}) {
  const ConfigLoadResult result = parse(text, overrides);
  EXPECT_TRUE(result.ok()) << all_errors(result);
  return result.config.value_or(MissionConfig{});
}

inline std::string all_warnings(const ConfigLoadResult& result) {
  std::string out;
  for (const ConfigDiagnostic& d : result.warnings) out += d.format() + "\n";
  return out;
}

// Exactly one diagnostic in `diagnostics`, from `source` at line:column for
// `key`, whose message contains `fragment`.
inline ::testing::AssertionResult is_single(const std::vector<ConfigDiagnostic>& diagnostics, std::string_view source,
                                            int line, int column, std::string_view key, std::string_view fragment) {
  std::string all;
  for (const ConfigDiagnostic& d : diagnostics) all += d.format() + "\n";
  if (diagnostics.size() != 1) return ::testing::AssertionFailure() << "expected one diagnostic, got:\n" << all;
  const ConfigDiagnostic& d = diagnostics.front();
  if (d.source != source || d.line != line || d.column != column || d.key != key ||
      d.message.find(fragment) == std::string::npos) {
    return ::testing::AssertionFailure() << "got " << d.format() << "\nwanted " << source << ":" << line << ":"
                                         << column << ": " << key << ": ...'" << fragment << "'...";
  }
  return ::testing::AssertionSuccess();
}

// The config refused with exactly that one error.
inline ::testing::AssertionResult has_single_error(const ConfigLoadResult& result, std::string_view source, int line,
                                                   int column, std::string_view key, std::string_view fragment) {
  if (result.config) return ::testing::AssertionFailure() << "config accepted";
  return is_single(result.errors, source, line, column, key, fragment);
}

// The config accepted with exactly that one warning.
inline ::testing::AssertionResult has_single_warning(const ConfigLoadResult& result, std::string_view source, int line,
                                                     int column, std::string_view key, std::string_view fragment) {
  if (!result.ok()) return ::testing::AssertionFailure() << "config refused:\n" << all_errors(result);
  return is_single(result.warnings, source, line, column, key, fragment);
}

class ScratchDirectory : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("uavgeo_test_config_" + std::to_string(::getpid()) + "_" + test->test_suite_name() + "_" + test->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, std::string_view text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  fs::path dir_;
};

struct CommandResult {
  int status = -1;
  std::string out;
  std::string err;
};

class CommandTest : public ScratchDirectory {
 protected:
  CommandResult run(const std::vector<std::string>& arguments) const {
    // Single quotes keep the shell away from [ ] in overrides.
    std::string command;
    const auto add_word = [&](std::string_view prefix, const std::string& word) {
      command.append(prefix).append("'").append(word).append("'");
    };
    add_word("", UAVGEO_EXECUTABLE);
    for (const std::string& argument : arguments) add_word(" ", argument);
    const fs::path out = dir_ / "stdout.txt";
    const fs::path err = dir_ / "stderr.txt";
    add_word(" >", out.string());
    add_word(" 2>", err.string());
    const int raw = std::system(command.c_str());
    return CommandResult{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, read_text(out), read_text(err)};
  }
};

using ValidateCommand = CommandTest;

}  // namespace uavgeo
