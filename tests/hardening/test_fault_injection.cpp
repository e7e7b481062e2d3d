// Fault injection on every input and output path of `uavgeo campaign`,
// `summary` and `compare` (issue #7): the output directory vanishing or
// turning read-only mid-campaign, a full disk, SIGKILL mid-write, truncated or
// foreign campaign files, and a config changed between interruption and
// resume. In every case: a clear message, a non-zero status that is not a
// crash, and no completed trial lost or silently corrupted — whatever a file
// claims as completed reads back bit for bit as the uninterrupted run.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/mount.h>
#include <unistd.h>

#include "montecarlo/h5_compare.hpp"
#include "support/test_files.hpp"
#include "support/run_process.hpp"
#include "uavgeo/montecarlo/campaign.hpp"
#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {
namespace {

namespace fs = std::filesystem;
using testing::compare_h5_files;
using testing::ProcessResult;
using testing::read_text;
using testing::run_process;
using testing::SignalWhen;

const std::string kConfig = std::string(UAVGEO_CONFIGS_DIR) + "/fig7a.yaml";
constexpr int kTrials = 60;
constexpr int kSignalled = 128;  // statuses above this are deaths by a signal: crashes here

std::vector<std::string> campaign_command(const fs::path& out, const std::vector<std::string>& extra = {},
                                          int threads = 2) {
  return testing::short_campaign_command(out, kTrials, "77", threads, extra);
}

std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool same_bytes(const auto& a, const auto& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

// The no-silent-corruption check: a file that still opens may only claim
// trials whose every row is the reference's, bit for bit. Returns how many.
std::int64_t expect_completed_trials_match(const fs::path& file_path, const fs::path& reference_path) {
  const CampaignFile file = CampaignFile::open(file_path, false);
  const CampaignFile reference = CampaignFile::open(reference_path, false);
  const std::vector<std::uint8_t> completed = file.completed();
  std::int64_t count = 0;
  TrialRecord got, want;
  for (std::size_t n = 0; n < completed.size(); ++n) {
    if (completed[n] == 0) continue;
    SCOPED_TRACE("trial " + std::to_string(n));
    file.read_trial(static_cast<std::int64_t>(n), got);
    reference.read_trial(static_cast<std::int64_t>(n), want);
    EXPECT_TRUE(same_bytes(got.uav_positions, want.uav_positions));
    EXPECT_TRUE(same_bytes(got.estimates, want.estimates));
    EXPECT_TRUE(same_bytes(got.crlb, want.crlb));
    EXPECT_TRUE(same_bytes(got.measurements, want.measurements));
    EXPECT_TRUE(same_bytes(got.estimator_status, want.estimator_status));
    ++count;
  }
  return count;
}

class FaultInjectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing::fresh_test_directory("uavgeo_fault");
    fs::create_directories(scratch());
    fs::create_directories(output_dir());
  }
  void TearDown() override {
    for (auto it = mounts_.rbegin(); it != mounts_.rend(); ++it) umount2(it->c_str(), MNT_DETACH);
    if (fs::exists(output_dir())) fs::permissions(output_dir(), fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(root_);
  }

  fs::path scratch() const { return root_ / "scratch"; }  // the child's captured output
  fs::path output_dir() const { return root_ / "out"; }
  fs::path reference() const { return root_ / "reference.h5"; }

  ProcessResult run(const std::vector<std::string>& argv, const std::optional<SignalWhen>& when = std::nullopt) {
    return run_process(argv, scratch(), when);
  }

  // The uninterrupted campaign every faulty one is compared with.
  void make_reference() {
    const ProcessResult result = run(campaign_command(reference()));
    ASSERT_EQ(result.exit_code, 0) << result.err;
  }

  // Runs `argv` and calls `fault` once, from this thread, as soon as the
  // child's stderr holds `trigger`. Returns the result and whether the fault
  // happened while the child still ran.
  std::pair<ProcessResult, bool> run_with_fault(const std::vector<std::string>& argv, const std::string& trigger,
                                                const std::function<void()>& fault) {
    ProcessResult result;
    std::atomic<bool> done{false};
    std::thread child([&] {
      result = run(argv);
      done = true;
    });
    bool injected = false;
    while (!done) {
      if (read_text(scratch() / "child.err").find(trigger) != std::string::npos) {
        fault();
        injected = !done;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    child.join();
    return {result, injected};
  }

  // Mounts a fresh tmpfs of `size` (e.g. "256k") at `where`, if permitted.
  bool mount_tmpfs(const fs::path& where, const std::string& size) {
    if (mount("tmpfs", where.c_str(), "tmpfs", 0, ("size=" + size).c_str()) != 0) return false;
    mounts_.push_back(where);
    return true;
  }

  // Makes `directory` read-only for this process's children. chmod does not
  // stop root, so as root a read-only bind mount of it onto itself; files
  // already open for writing stay writable either way, only new names fail.
  bool make_read_only(const fs::path& directory) {
    if (geteuid() != 0) {
      fs::permissions(directory, fs::perms::owner_read | fs::perms::owner_exec);
      return true;
    }
    if (mount(directory.c_str(), directory.c_str(), nullptr, MS_BIND, nullptr) != 0) return false;
    mounts_.push_back(directory);
    return mount(nullptr, directory.c_str(), nullptr, MS_REMOUNT | MS_BIND | MS_RDONLY, nullptr) == 0;
  }
  void make_writable(const fs::path& directory) {
    if (geteuid() != 0) {
      fs::permissions(directory, fs::perms::owner_all);
      return;
    }
    umount2(directory.c_str(), MNT_DETACH);
    mounts_.erase(std::remove(mounts_.begin(), mounts_.end(), directory), mounts_.end());
  }

  fs::path root_;
  std::vector<fs::path> mounts_;
};

TEST_F(FaultInjectionTest, OutputDirectoryRemovedMidCampaignFailsClearly) {
  const fs::path out = output_dir() / "c.h5";
  const auto [result, injected] = run_with_fault(campaign_command(out), "progress: ", [&] {
    fs::remove_all(output_dir());
  });
  ASSERT_TRUE(injected) << "the campaign ended before the directory was removed";
  EXPECT_EQ(result.exit_code, 1) << result.err;
  EXPECT_NE(result.err.find("finishing the campaign failed"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("c.h5"), std::string::npos) << result.err;
}

TEST_F(FaultInjectionTest, OutputDirectoryTurningReadOnlyKeepsEveryTrialForAResume) {
  make_reference();
  const fs::path out = output_dir() / "c.h5";
  bool read_only = false;
  const auto [result, injected] = run_with_fault(campaign_command(out), "progress: ", [&] {
    read_only = make_read_only(output_dir());
  });
  if (!read_only) GTEST_SKIP() << "cannot make a directory read-only here (root without CAP_SYS_ADMIN)";
  ASSERT_TRUE(injected) << "the campaign ended before the directory became read-only";
  // The rename to the final name is what fails: status 1, the cause, and the
  // partial file with every trial.
  EXPECT_EQ(result.exit_code, 1) << result.err;
  EXPECT_NE(result.err.find("c.h5"), std::string::npos) << result.err;
  make_writable(output_dir());
  ASSERT_FALSE(fs::exists(out));
  ASSERT_TRUE(fs::exists(partial_path(out)));
  EXPECT_EQ(expect_completed_trials_match(partial_path(out), reference()), kTrials);

  const ProcessResult resumed = run(campaign_command(out, {"--resume"}));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(compare_h5_files(reference().string(), out.string()), "");
}

TEST_F(FaultInjectionTest, FullDiskFailsClearlyAndKeepsOnlyIntactTrials) {
  make_reference();
  // A quarter of the reference: the disk fills up a few trials in.
  const auto size_kib = std::to_string(std::max<std::uintmax_t>(64, fs::file_size(reference()) / 4096)) + "k";
  if (!mount_tmpfs(output_dir(), size_kib)) GTEST_SKIP() << "cannot mount a tmpfs here (needs CAP_SYS_ADMIN)";
  const fs::path out = output_dir() / "c.h5";
  const ProcessResult result = run(campaign_command(out));
  EXPECT_EQ(result.exit_code, 1) << result.err;
  EXPECT_NE(result.err.find("c.h5.partial"), std::string::npos) << result.err;
  EXPECT_FALSE(fs::exists(out));

  // Room again (the partial file copied to a roomy disk): whatever the file
  // claims is intact, and a resume finishes the campaign exactly.
  const fs::path moved = root_ / "c.h5";
  if (!fs::exists(partial_path(out))) return;  // nothing kept: nothing to corrupt
  fs::copy_file(partial_path(out), partial_path(moved));
  try {
    expect_completed_trials_match(partial_path(moved), reference());
  } catch (const std::exception& e) {
    // Unreadable is allowed (HDF5 1.10 has no journal) if resume says so.
    const ProcessResult refused = run(campaign_command(moved, {"--resume"}));
    EXPECT_EQ(refused.exit_code, 2) << refused.err;
    EXPECT_NE(refused.err.find("--force"), std::string::npos) << refused.err;
    return;
  }
  const ProcessResult resumed = run(campaign_command(moved, {"--resume"}));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(compare_h5_files(reference().string(), moved.string()), "");
}

// The file is flushed as soon as it is created; with no flush due before the
// kill, that is what the disk holds: no trial marked, and a resume that runs
// them all gives the uninterrupted file.
TEST_F(FaultInjectionTest, SigkillThenResumeGivesTheUninterruptedResult) {
  make_reference();
  const fs::path out = output_dir() / "c.h5";
  const ProcessResult killed =
      run(campaign_command(out, {"--flush-interval", "1e9"}, 1), SignalWhen{SIGKILL, "(80%)"});
  ASSERT_TRUE(killed.signal_sent) << killed.err;
  ASSERT_EQ(killed.exit_code, 128 + SIGKILL);
  ASSERT_FALSE(fs::exists(out));
  EXPECT_EQ(expect_completed_trials_match(partial_path(out), reference()), 0);

  const ProcessResult resumed = run(campaign_command(out, {"--resume"}));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(compare_h5_files(reference().string(), out.string()), "");
}

// Flushing after every trial, the kill may land anywhere, in the middle of a
// flush too. HDF5 1.10 keeps no journal, so the file may then be unreadable
// and the resume must refuse it cleanly; if it opens, every trial it marks is
// the reference's bit for bit (rows first, marks after them), and the resume
// finishes it exactly.
TEST_F(FaultInjectionTest, SigkillAmidFlushesLeavesOnlyIntactTrialsMarked) {
  make_reference();
  for (const char* when : {"(30%)", "(60%)", "(90%)"}) {
    SCOPED_TRACE(when);
    const fs::path out = output_dir() / (std::string("c") + when[1] + ".h5");
    const ProcessResult killed =
        run(campaign_command(out, {"--flush-interval", "1e-9"}, 1), SignalWhen{SIGKILL, when});
    ASSERT_TRUE(killed.signal_sent) << killed.err;
    ASSERT_EQ(killed.exit_code, 128 + SIGKILL);
    const std::string before = file_bytes(partial_path(out));
    bool readable = true;
    try {
      expect_completed_trials_match(partial_path(out), reference());
    } catch (const std::exception&) {
      readable = false;
    }
    const ProcessResult resumed = run(campaign_command(out, {"--resume"}));
    if (readable) {
      ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
      EXPECT_EQ(compare_h5_files(reference().string(), out.string()), "");
    } else {
      EXPECT_EQ(resumed.exit_code, 2) << resumed.err;
      EXPECT_NE(resumed.err.find("cannot resume from"), std::string::npos) << resumed.err;
      EXPECT_NE(resumed.err.find("--force"), std::string::npos) << resumed.err;
      EXPECT_EQ(file_bytes(partial_path(out)), before) << "a refused resume must not touch the file";
    }
  }
}

// Writes a small HDF5 file that is not a campaign: one dataset, no attributes.
void write_foreign_hdf5(const fs::path& path) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t dims[1] = {3};
  const hid_t space = H5Screate_simple(1, dims, nullptr);
  const hid_t set = H5Dcreate2(file, "config", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const double values[3] = {1, 2, 3};
  H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values);
  H5Dclose(set);
  H5Sclose(space);
  H5Fclose(file);
}

// A campaign file with one per-trial dataset removed.
void write_without_dataset(const fs::path& from, const fs::path& path, const char* dataset) {
  fs::copy_file(from, path);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  H5Ldelete(file, dataset, H5P_DEFAULT);
  H5Fclose(file);
}

TEST_F(FaultInjectionTest, BrokenCampaignFilesAreRefusedBySummaryCompareAndResume) {
  make_reference();
  const std::string whole = file_bytes(reference());
  struct Broken {
    std::string name;
    std::function<void(const fs::path&)> write;
  };
  const auto truncated_to = [&](std::size_t size) {
    return [&whole, size](const fs::path& path) { std::ofstream(path, std::ios::binary) << whole.substr(0, size); };
  };
  const std::vector<Broken> cases{
      {"empty", truncated_to(0)},
      {"superblock only", truncated_to(512)},
      {"truncated to half", truncated_to(whole.size() / 2)},
      {"last byte missing", truncated_to(whole.size() - 1)},
      {"text", [](const fs::path& path) { std::ofstream(path) << "name: not-a-campaign\n"; }},
      {"foreign HDF5", write_foreign_hdf5},
      {"no /trials/completed",
       [&](const fs::path& path) { write_without_dataset(reference(), path, "/trials/completed"); }},
      {"no /trials/estimate",
       [&](const fs::path& path) { write_without_dataset(reference(), path, "/trials/estimate"); }},
  };
  for (const Broken& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path bad = output_dir() / "bad.h5";
    fs::remove(bad);
    c.write(bad);
    const std::string bytes = file_bytes(bad);

    const ProcessResult summary = run({UAVGEO_EXECUTABLE, "summary", bad.string()});
    EXPECT_EQ(summary.exit_code, 2) << summary.err;
    EXPECT_NE(summary.err.find("uavgeo summary: error: "), std::string::npos) << summary.err;

    const ProcessResult compare = run({UAVGEO_EXECUTABLE, "compare", reference().string(), bad.string()});
    EXPECT_EQ(compare.exit_code, 2) << compare.err;
    EXPECT_NE(compare.err.find("uavgeo compare: error: "), std::string::npos) << compare.err;

    // As the final output and as the partial one of a resumed campaign.
    const ProcessResult as_final = run(campaign_command(bad, {"--resume"}));
    EXPECT_EQ(as_final.exit_code, 2) << as_final.err;
    EXPECT_NE(as_final.err.find("--force"), std::string::npos) << as_final.err;
    fs::rename(bad, partial_path(bad));
    const ProcessResult as_partial = run(campaign_command(bad, {"--resume"}));
    EXPECT_EQ(as_partial.exit_code, 2) << as_partial.err;
    EXPECT_NE(as_partial.err.find("cannot resume from"), std::string::npos) << as_partial.err;
    EXPECT_EQ(file_bytes(partial_path(bad)), bytes) << "a refused resume must not touch the file";
    fs::remove(partial_path(bad));
  }
}

TEST_F(FaultInjectionTest, ConfigChangedBetweenInterruptionAndResumeIsRefused) {
  make_reference();
  const fs::path out = output_dir() / "c.h5";
  const ProcessResult interrupted = run(campaign_command(out), SignalWhen{SIGINT, "progress: "});
  ASSERT_EQ(interrupted.exit_code, 130) << interrupted.err;
  const std::string before = file_bytes(partial_path(out));

  // The config file itself edited, then an override: both refused, untouched.
  const fs::path edited = output_dir() / "edited.yaml";
  std::string yaml = read_text(kConfig);
  yaml.replace(yaml.find("beta_max: 10"), 12, "beta_max: 11");
  std::ofstream(edited) << yaml;
  std::vector<std::string> from_edited = campaign_command(out, {"--resume"});
  from_edited[2] = edited.string();
  for (const auto& argv : {from_edited, campaign_command(out, {"--resume", "--set", "planner.min_range=4000"})}) {
    const ProcessResult refused = run(argv);
    EXPECT_EQ(refused.exit_code, 2) << refused.err;
    EXPECT_NE(refused.err.find("cannot resume from"), std::string::npos) << refused.err;
    EXPECT_EQ(file_bytes(partial_path(out)), before);
  }
  const ProcessResult resumed = run(campaign_command(out, {"--resume"}));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(compare_h5_files(reference().string(), out.string()), "");
}

}  // namespace
}  // namespace uavgeo
