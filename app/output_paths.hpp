// An output never replaces an input (issue 24): each command that reads
// files and writes others checks every output against every input before it
// writes anything, and refuses with status 2. Paths are compared as files,
// not as text, so that a symlink, "./", "..", or a hard link to an input is
// caught like the input's own name.
#pragma once

#include <sys/stat.h>

#include <filesystem>
#include <initializer_list>
#include <iostream>
#include <span>
#include <string>
#include <string_view>
#include <system_error>

namespace uavgeo::cli {

// True when `a` and `b` name one file: the same device and inode when both
// exist (through symlinks and hard links), else the same canonical folder
// and name, for an output that does not exist yet.
inline bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  struct stat a_status {};
  struct stat b_status {};
  if (::stat(a.c_str(), &a_status) == 0 && ::stat(b.c_str(), &b_status) == 0)
    return a_status.st_dev == b_status.st_dev && a_status.st_ino == b_status.st_ino;
  std::error_code a_error;
  std::error_code b_error;
  const std::filesystem::path a_canonical = std::filesystem::weakly_canonical(a, a_error);
  const std::filesystem::path b_canonical = std::filesystem::weakly_canonical(b, b_error);
  return !a_error && !b_error && a_canonical == b_canonical;
}

// Why writing `output` would replace one of `inputs`, naming both, or empty.
// Besides `output` itself, OUTPUT.partial is checked: write_file_atomically
// and the campaign writer create it first and rename it over `output`, so
// `summary run.h5.partial --csv run.h5` would truncate its own input.
// `option` names the output in the message ("--csv").
inline std::string output_replaces_input(std::string_view option, const std::filesystem::path& output,
                                         std::span<const std::filesystem::path> inputs) {
  std::filesystem::path partial = output;
  partial += ".partial";
  for (const std::filesystem::path& input : inputs) {
    if (same_file(output, input)) {
      return std::string(option) + " " + output.string() + " is the input " + input.string() +
             " (the same file); writing it would replace what is read: choose another output";
    }
    if (same_file(partial, input)) {
      return std::string(option) + " " + output.string() + " is written through " + partial.string() +
             ", which is the input " + input.string() + ": choose another output";
    }
  }
  return {};
}

struct NamedOutput {
  std::string_view option;  // "--csv"; for an output folder's file, the file's role
  std::filesystem::path path;
};

// Checks each output that is set (an empty path is an option not given)
// against `inputs`; prints "uavgeo COMMAND: error: ..." for the first one
// that would replace an input and returns false, so the command exits with
// kExitBadInput before it writes anything. A new command calls it first:
//   if (!outputs_spare_inputs("report", {{"--out", out}}, inputs)) return kExitBadInput;
inline bool outputs_spare_inputs(std::string_view command, std::initializer_list<NamedOutput> outputs,
                                 std::span<const std::filesystem::path> inputs) {
  for (const NamedOutput& output : outputs) {
    if (output.path.empty()) continue;
    if (const std::string refusal = output_replaces_input(output.option, output.path, inputs); !refusal.empty()) {
      std::cerr << "uavgeo " << command << ": error: " << refusal << '\n';
      return false;
    }
  }
  return true;
}

}  // namespace uavgeo::cli
