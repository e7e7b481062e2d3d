#include "uavgeo/core/config_yaml.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "config_document.hpp"
#include "config_override.hpp"
#include "config_schema.hpp"

namespace uavgeo {

using config_yaml::Diagnostics;
using config_yaml::Location;
using config_yaml::Node;
using config_yaml::TextOrigin;

namespace {

// Reading the file, before yaml-cpp sees any of it: yaml-cpp parses a whole
// text at once, so a 60 MB file or /dev/zero would cost seconds and
// gigabytes before any check could run.

std::string too_large() {
  return "holds more than " + std::to_string(kMaxConfigBytes) +
         " bytes (1 MiB), the most a config may have; mission configs are a few kB";
}

class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

std::string system_error(std::string_view what) {
  return std::string(what) + ": " + std::generic_category().message(errno);
}

}  // namespace

ConfigLoadResult parse_mission_config(std::string_view yaml_text, std::string_view source_name,
                                      const std::vector<std::string>& overrides) {
  Diagnostics diagnostics;
  const std::string source(source_name);
  if (yaml_text.size() > kMaxConfigBytes) {
    diagnostics.error(Location{source, 0, 0, ""}, "", too_large());
    return std::move(diagnostics).take_sorted(std::nullopt);
  }
  std::optional<Node> root = config_yaml::parse_document(std::string(yaml_text), TextOrigin{source, "", 0},
                                                         Location{source, 1, 1, ""}, diagnostics);
  std::optional<MissionConfig> config;
  if (root) {
    for (const std::string& text : overrides) config_yaml::apply_override(text, *root, diagnostics);
    config = config_yaml::read_mission(*root, diagnostics);
  }
  return std::move(diagnostics).take_sorted(std::move(config));
}

std::string config_yaml::read_config_file(const std::string& path, std::string& text) {
  // Without O_NONBLOCK, opening a FIFO that has no writer waits forever; the
  // FIFO is refused below without being read.
  const FileDescriptor file(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
  if (file.get() < 0) return system_error("cannot open");
  struct stat status {};
  if (::fstat(file.get(), &status) != 0) return system_error("cannot read");
  if (S_ISDIR(status.st_mode)) return "is a directory, not a config file";
  // A device or pipe may never end (/dev/zero) or never begin (a FIFO).
  if (!S_ISREG(status.st_mode)) return "is not a regular file (a device, pipe or socket): give a config file";
  if (static_cast<std::uintmax_t>(status.st_size) > kMaxConfigBytes) return too_large();
  // One byte past the cap tells a file that grew while being read.
  text.resize(kMaxConfigBytes + 1);
  std::size_t size = 0;
  while (size < text.size()) {
    const ssize_t got = ::read(file.get(), text.data() + size, text.size() - size);
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      return system_error("cannot read");
    }
    size += static_cast<std::size_t>(got);
  }
  if (size > kMaxConfigBytes) return too_large();
  text.resize(size);
  return "";
}

ConfigLoadResult load_mission_config(const std::string& path, const std::vector<std::string>& overrides) {
  std::string text;
  if (const std::string refusal = config_yaml::read_config_file(path, text); !refusal.empty()) {
    return ConfigLoadResult{std::nullopt, {ConfigDiagnostic{path, 0, 0, "", refusal}}, {}};
  }
  return parse_mission_config(text, path, overrides);
}

}  // namespace uavgeo
