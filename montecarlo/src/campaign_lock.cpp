#include "uavgeo/montecarlo/campaign_lock.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <set>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace uavgeo {
namespace {

// A holder that removes its lock file between another process's open() and
// fcntl() leaves that process locking an unlinked file; it then checks the
// name again and retries. More than a few rounds means something else keeps
// replacing the file.
constexpr int kAcquireAttempts = 8;

using FileId = std::pair<dev_t, ino_t>;

// The lock files this process holds. An OFD lock conflicts with other open
// file descriptions of the same process too, so a resume reading its own
// partial file must know that the lock it would see is its own.
std::mutex g_held_mutex;
std::set<FileId> g_held;

FileId file_id(const struct stat& info) { return {info.st_dev, info.st_ino}; }

bool held_here(const FileId& id) {
  const std::lock_guard lock(g_held_mutex);
  return g_held.contains(id);
}

struct flock whole_file(short type) {
  struct flock range {};
  range.l_type = type;
  range.l_whence = SEEK_SET;
  range.l_start = 0;
  range.l_len = 0;  // to the end, however the file grows
  return range;
}

std::string system_error_text(int error) { return std::strerror(error); }

// "process PID on HOST" from the holder's lock file, as far as it is written.
std::string holder_of(int descriptor) {
  std::array<char, 512> text{};
  const ssize_t size = pread(descriptor, text.data(), text.size() - 1, 0);
  std::string holder(text.data(), size > 0 ? static_cast<std::size_t>(size) : 0);
  while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
  const std::size_t space = holder.find(' ');
  if (holder.empty() || space == std::string::npos) return "another process";
  return "process " + holder.substr(0, space) + " on " + holder.substr(space + 1);
}

std::string in_use_message(const std::filesystem::path& file, int descriptor) {
  return file.string() + " is in use by " + holder_of(descriptor) +
         " (a campaign is writing it); wait for it to finish, or stop it (its completed trials are kept) and "
         "continue it with --resume";
}

std::string host_name() {
  std::array<char, 256> name{};
  if (gethostname(name.data(), name.size() - 1) != 0) return "an unknown host";
  return name.data();
}

}  // namespace

std::filesystem::path lock_path(const std::filesystem::path& output) {
  std::filesystem::path path = output;
  path += ".lock";
  return path;
}

CampaignLock::CampaignLock(int descriptor, std::filesystem::path path)
    : descriptor_(descriptor), path_(std::move(path)) {}

CampaignLock::CampaignLock(CampaignLock&& other) noexcept
    : descriptor_(std::exchange(other.descriptor_, -1)), path_(std::move(other.path_)) {}

CampaignLock& CampaignLock::operator=(CampaignLock&& other) noexcept {
  if (this != &other) {
    release();
    descriptor_ = std::exchange(other.descriptor_, -1);
    path_ = std::move(other.path_);
  }
  return *this;
}

CampaignLock::~CampaignLock() { release(); }

void CampaignLock::release() noexcept {
  if (descriptor_ < 0) return;
  struct stat info {};
  if (fstat(descriptor_, &info) == 0) {
    const std::lock_guard lock(g_held_mutex);
    g_held.erase(file_id(info));
  }
  // Removed while still locked: a process that opened it meanwhile finds the
  // name gone once it holds the lock, and starts again with a new file.
  unlink(path_.c_str());
  close(descriptor_);
  descriptor_ = -1;
}

std::variant<CampaignLock, std::string> CampaignLock::acquire(const std::filesystem::path& output) {
  const std::filesystem::path path = lock_path(output);
  for (int attempt = 0; attempt < kAcquireAttempts; ++attempt) {
    // O_NONBLOCK and O_NOFOLLOW: a FIFO or a symbolic link planted under the
    // lock's name must not hang the campaign or lock something else.
    const int descriptor = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0644);
    if (descriptor < 0) {
      return "cannot create the lock file " + path.string() + " (" + system_error_text(errno) +
             "); check that its directory exists and is writable";
    }
    struct stat opened {};
    if (fstat(descriptor, &opened) != 0 || !S_ISREG(opened.st_mode)) {
      close(descriptor);
      return path.string() + " is not a regular file; remove it (it is the lock of the campaign at " +
             output.string() + ")";
    }
    struct flock range = whole_file(F_WRLCK);
    if (fcntl(descriptor, F_OFD_SETLK, &range) != 0) {
      const int error = errno;
      std::string why = error == EAGAIN || error == EACCES
                            ? in_use_message(output, descriptor)
                            : "cannot lock " + path.string() + " (" + system_error_text(error) + ")";
      close(descriptor);
      return why;
    }
    struct stat named {};
    if (stat(path.c_str(), &named) != 0 || file_id(named) != file_id(opened)) {
      close(descriptor);  // the previous holder removed it after our open(): try the new one
      continue;
    }
    const std::string holder = std::to_string(getpid()) + " " + host_name() + "\n";
    if (ftruncate(descriptor, 0) != 0 ||
        pwrite(descriptor, holder.data(), holder.size(), 0) != static_cast<ssize_t>(holder.size())) {
      const int error = errno;
      unlink(path.c_str());
      close(descriptor);
      return "cannot write the lock file " + path.string() + " (" + system_error_text(error) + ")";
    }
    {
      const std::lock_guard lock(g_held_mutex);
      g_held.insert(file_id(opened));
    }
    return CampaignLock(descriptor, path);
  }
  return "cannot lock " + path.string() + ": it keeps being replaced by another process";
}

std::string campaign_in_use(const std::filesystem::path& file) {
  // A campaign writes only its partial file; OUT is replaced by a rename at
  // the end, so a reader of OUT keeps reading the file it opened.
  if (file.extension() != ".partial") return {};
  std::filesystem::path output = file;
  output.replace_extension();
  const std::filesystem::path path = lock_path(output);
  const int descriptor = open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (descriptor < 0) return {};  // no lock file: nobody is writing it
  struct stat info {};
  std::string message;
  if (fstat(descriptor, &info) == 0 && S_ISREG(info.st_mode) && !held_here(file_id(info))) {
    struct flock range = whole_file(F_WRLCK);
    if (fcntl(descriptor, F_OFD_GETLK, &range) == 0 && range.l_type != F_UNLCK) {
      message = file.string() + " is in use by " + holder_of(descriptor) +
                " (a campaign is writing it); read it once the campaign has finished or stopped";
    }
  }
  close(descriptor);
  return message;
}

}  // namespace uavgeo
