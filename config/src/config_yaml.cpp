#include "uavgeo/config/config_yaml.hpp"

#include <fcntl.h>
#include <poll.h>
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

std::string config_source_name(const std::string& path) { return path == "-" ? "<stdin>" : path; }

std::string config_yaml::read_config_file(const std::string& path, std::string& text) {
  const bool standard_input = path == "-";
  // Without O_NONBLOCK, opening a FIFO that has no writer waits before the
  // type of the file is known (and a device is refused).
  const FileDescriptor file(standard_input ? ::dup(STDIN_FILENO)
                                           : ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
  if (file.get() < 0) return system_error(standard_input ? "cannot read standard input" : "cannot open");
  struct stat status {};
  if (::fstat(file.get(), &status) != 0) return system_error("cannot read");
  if (S_ISDIR(status.st_mode)) return "is a directory, not a config file";
  // A device may never end (/dev/zero) or wait for typing (a terminal); a
  // pipe (`<(cat x.yaml)`, `-` fed by `cat x.yaml |`) is read like a file,
  // up to the same cap.
  if (!S_ISREG(status.st_mode) && !S_ISFIFO(status.st_mode)) {
    return standard_input ? "standard input is a terminal or device, not a config: pipe one in (cat x.yaml | ...)"
                          : "is a device or socket, not a config file: give a config file or a pipe";
  }
  if (static_cast<std::uintmax_t>(status.st_size) > kMaxConfigBytes) return too_large();
  // One byte past the cap tells a file that grew while being read, or a
  // pipe that holds more.
  text.resize(kMaxConfigBytes + 1);
  std::size_t size = 0;
  while (size < text.size()) {
    // A FIFO opened without blocking reads as ended until its writer comes;
    // Linux's poll waits for that writer's data or its close (not before
    // one has been seen), as a blocking open and read would.
    if (S_ISFIFO(status.st_mode)) {
      pollfd readable{.fd = file.get(), .events = POLLIN, .revents = 0};
      if (::poll(&readable, 1, -1) < 0) {
        if (errno == EINTR) continue;
        return system_error("cannot read");
      }
    }
    const ssize_t got = ::read(file.get(), text.data() + size, text.size() - size);
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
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
  const std::string name = config_source_name(path);
  if (const std::string refusal = config_yaml::read_config_file(path, text); !refusal.empty()) {
    return ConfigLoadResult{std::nullopt, {ConfigDiagnostic{name, 0, 0, "", refusal}}, {}};
  }
  return parse_mission_config(text, name, overrides);
}

}  // namespace uavgeo
