// One writer per campaign output. A running campaign holds an exclusive lock
// on OUT.lock beside its OUT.partial, so that a second campaign on the same
// --out (even with --force) is refused instead of truncating the running
// one's file, and a reader of OUT.partial is told who is writing it rather
// than getting HDF5's "unable to lock file".
//
// The lock is a Linux open-file-description lock (fcntl F_OFD_SETLK) on a
// file of its own: the kernel drops it when the holder dies, however it dies,
// so a killed campaign never leaves a stale lock, and it is separate from the
// flock that HDF5 takes on the data file itself. The file holds
// "PID HOST" of the holder for the messages; it is removed on release.
#pragma once

#include <filesystem>
#include <string>
#include <variant>

namespace uavgeo {

// OUT.lock for the campaign whose final output is OUT.
std::filesystem::path lock_path(const std::filesystem::path& output);

class CampaignLock {
 public:
  CampaignLock(CampaignLock&& other) noexcept;
  CampaignLock& operator=(CampaignLock&& other) noexcept;
  CampaignLock(const CampaignLock&) = delete;
  CampaignLock& operator=(const CampaignLock&) = delete;
  ~CampaignLock();

  // The lock of the campaign at `output`, or why it cannot be had: "... is in
  // use by process PID on HOST", or the system error.
  static std::variant<CampaignLock, std::string> acquire(const std::filesystem::path& output);

 private:
  CampaignLock(int descriptor, std::filesystem::path path);
  void release() noexcept;

  int descriptor_ = -1;
  std::filesystem::path path_;
};

// Empty unless `file` is an OUT.partial that another process is writing,
// else "FILE is in use by process PID on HOST (a campaign is writing it)".
// A finished OUT is never in use: a campaign replacing it (--force) does so
// by a rename at its end, which leaves its readers their file. Locks held by
// this process do not count: a resume reads the partial file it has locked.
std::string campaign_in_use(const std::filesystem::path& file);

}  // namespace uavgeo
