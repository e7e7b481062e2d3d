// The MPI side of a campaign (SPEC §8): which rank this process is among how
// many, and the few collectives the campaign needs, on plain bytes. Built
// without MPI (UAVGEO_WITH_MPI off) it is a world of one rank.
//
// MPI is initialized only when an MPI launcher started the process (mpirun
// sets its rank variables), so a plain `uavgeo campaign` never pays for MPI
// start-up. Only the thread that made the session calls MPI
// (MPI_THREAD_FUNNELED): OpenMP threads never do.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace uavgeo {

class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }
  // Set when a launcher started several ranks but this build has no MPI:
  // each would run the whole campaign on its own, so the campaign refuses.
  const std::string& configuration_error() const { return configuration_error_; }

  // Rank 0's `bytes` on every rank (resized on the others).
  void broadcast(std::vector<std::byte>& bytes) const;
  // Every rank's `bytes`, in rank order, on rank 0; empty elsewhere.
  std::vector<std::vector<std::byte>> gather(std::span<const std::byte> bytes) const;

 private:
  int rank_ = 0;
  int size_ = 1;
  // Read only by an MPI build; the layout is one for both, so that the
  // header means the same to every translation unit.
  [[maybe_unused]] bool initialized_here_ = false;
  std::string configuration_error_;
};

}  // namespace uavgeo
