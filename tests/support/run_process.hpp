// Test helper: runs the uavgeo executable (or mpirun) as a child process with
// its output captured to files, optionally signalling it once its stderr
// shows a given text, as a user pressing Ctrl-C would after seeing progress.
// ChildProcess is the same child for tests that do something else while it
// runs: start a second process against the same files, read its stderr
// through a pipe and close it early, or run it under a file-size limit.
#pragma once

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace uavgeo::testing {

struct ProcessResult {
  int exit_code = -1;  // the exit status, or 128 + signal if killed by one
  std::string out;
  std::string err;
  bool signal_sent = false;
};

struct SignalWhen {
  int signal = SIGINT;
  std::string stderr_contains;  // send once stderr holds this text
};

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct ChildOptions {
  // Its stderr goes to a pipe whose read end `stderr_pipe()` returns, rather
  // than to a file.
  bool stderr_to_pipe = false;
  // RLIMIT_FSIZE in bytes (ulimit -f), when set.
  std::optional<rlim_t> file_size_limit;
  // Signals the child starts with ignored, as `nohup` leaves SIGHUP.
  std::vector<int> ignored_signals;
};

class ChildProcess {
 public:
  // `scratch` must be a directory of the test's own; each child needs a
  // `name` of its own there.
  ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& scratch,
               const std::string& name = "child", const ChildOptions& options = {})
      : out_path_(scratch / (name + ".out")), err_path_(scratch / (name + ".err")) {
    int pipe_ends[2] = {-1, -1};
    if (options.stderr_to_pipe && pipe(pipe_ends) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ == 0) {
      const int out = open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err =
          options.stderr_to_pipe ? pipe_ends[1] : open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(out, STDOUT_FILENO);
      dup2(err, STDERR_FILENO);
      if (options.stderr_to_pipe) close(pipe_ends[0]);
      const int null = open("/dev/null", O_RDONLY);
      dup2(null, STDIN_FILENO);
      for (const int ignored : options.ignored_signals) std::signal(ignored, SIG_IGN);
      if (options.file_size_limit) {
        const rlimit limit{*options.file_size_limit, *options.file_size_limit};
        setrlimit(RLIMIT_FSIZE, &limit);
      }
      std::vector<char*> args;
      for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
    if (options.stderr_to_pipe) {
      close(pipe_ends[1]);
      stderr_pipe_ = pipe_ends[0];
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() {
    if (!waited_) {
      kill(pid_, SIGKILL);
      wait();
    }
    close_stderr_pipe();
  }

  pid_t pid() const { return pid_; }
  int stderr_pipe() const { return stderr_pipe_; }
  void close_stderr_pipe() {
    if (stderr_pipe_ >= 0) close(stderr_pipe_);
    stderr_pipe_ = -1;
  }
  std::string err_so_far() const { return read_text(err_path_); }

  // True once stderr (a file) holds `text` while the child runs (so that a
  // signal still reaches it); false if it ended first or `timeout` passed.
  template <typename Duration = std::chrono::seconds>
  bool wait_for_stderr(const std::string& text, Duration timeout = std::chrono::seconds(120)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (exited()) return false;
      if (err_so_far().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }

  void signal(int signal_number) const { kill(pid_, signal_number); }

  ProcessResult wait() {
    if (!waited_) {
      waitpid(pid_, &status_, 0);
      waited_ = true;
    }
    return result();
  }

 private:
  bool exited() {
    if (!waited_ && waitpid(pid_, &status_, WNOHANG) == pid_) waited_ = true;
    return waited_;
  }

  ProcessResult result() const {
    ProcessResult result;
    result.exit_code = WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_);
    result.out = read_text(out_path_);
    result.err = read_text(err_path_);
    return result;
  }

  std::filesystem::path out_path_, err_path_;
  pid_t pid_ = -1;
  int stderr_pipe_ = -1;
  int status_ = 0;
  bool waited_ = false;
};

inline ProcessResult run_process(const std::vector<std::string>& argv, const std::filesystem::path& scratch,
                                 const std::optional<SignalWhen>& signal_when = std::nullopt) {
  ChildProcess child(argv, scratch);
  bool signal_sent = false;
  if (signal_when && child.wait_for_stderr(signal_when->stderr_contains, std::chrono::hours(1))) {
    child.signal(signal_when->signal);
    signal_sent = true;
  }
  ProcessResult result = child.wait();
  result.signal_sent = signal_sent;
  std::filesystem::remove(scratch / "child.out");
  std::filesystem::remove(scratch / "child.err");
  return result;
}

}  // namespace uavgeo::testing
