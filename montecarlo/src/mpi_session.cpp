#include "uavgeo/montecarlo/mpi_session.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#ifdef UAVGEO_WITH_MPI
#include <mpi.h>
#endif

namespace uavgeo {
namespace {

// The world size an MPI launcher announced through the environment (Open MPI,
// MPICH/Hydra and Slurm's PMI), or 1 when none started this process.
int launcher_world_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* value = std::getenv(name)) return std::max(1, std::atoi(value));
  }
  if (std::getenv("PMIX_RANK") != nullptr) return 2;  // PMIx without a size: assume a real launch
  return 1;
}

#ifdef UAVGEO_WITH_MPI
int checked_count(std::size_t bytes) {
  if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::length_error("MPI message over 2 GiB; use smaller batches");
  }
  return static_cast<int>(bytes);
}
#endif

}  // namespace

MpiSession::MpiSession() {
  const int launched = launcher_world_size();
#ifdef UAVGEO_WITH_MPI
  if (launched > 1) {
    int already = 0;
    MPI_Initialized(&already);
    if (already == 0) {
      int provided = 0;
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
      initialized_here_ = true;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
#else
  if (launched > 1) {
    configuration_error_ = "started as one of " + std::to_string(launched) +
                           " MPI ranks, but this uavgeo was built without MPI (UAVGEO_WITH_MPI=OFF); "
                           "run it without mpirun, or rebuild with MPI";
  }
#endif
}

MpiSession::~MpiSession() {
#ifdef UAVGEO_WITH_MPI
  if (initialized_here_) MPI_Finalize();
#endif
}

void MpiSession::broadcast(std::vector<std::byte>& bytes) const {
#ifdef UAVGEO_WITH_MPI
  if (size_ == 1) return;
  unsigned long long size = bytes.size();
  MPI_Bcast(&size, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  bytes.resize(size);
  MPI_Bcast(bytes.data(), checked_count(bytes.size()), MPI_BYTE, 0, MPI_COMM_WORLD);
#else
  (void)bytes;
#endif
}

std::vector<std::vector<std::byte>> MpiSession::gather(std::span<const std::byte> bytes) const {
#ifdef UAVGEO_WITH_MPI
  if (size_ > 1) {
    const int count = checked_count(bytes.size());
    std::vector<int> counts(is_root() ? static_cast<std::size_t>(size_) : 0);
    MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::vector<int> offsets(counts.size(), 0);
    std::size_t total = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
      offsets[r] = checked_count(total);
      total += static_cast<std::size_t>(counts[r]);
    }
    std::vector<std::byte> all(total);
    MPI_Gatherv(bytes.data(), count, MPI_BYTE, all.data(), counts.data(), offsets.data(), MPI_BYTE, 0,
                MPI_COMM_WORLD);
    std::vector<std::vector<std::byte>> by_rank;
    for (std::size_t r = 0; r < counts.size(); ++r) {
      const auto begin = all.begin() + offsets[r];
      by_rank.emplace_back(begin, begin + counts[r]);
    }
    return by_rank;
  }
#endif
  return {std::vector<std::byte>(bytes.begin(), bytes.end())};
}

}  // namespace uavgeo
