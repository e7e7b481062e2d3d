// Test helper: runs the uavgeo executable (or mpirun) as a child process with
// its output captured to files, optionally signalling it once its stderr
// shows a given text, as a user pressing Ctrl-C would after seeing progress.
#pragma once

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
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

inline ProcessResult run_process(const std::vector<std::string>& argv, const std::filesystem::path& scratch,
                                 const std::optional<SignalWhen>& signal_when = std::nullopt) {
  const std::filesystem::path out_path = scratch / "child.out", err_path = scratch / "child.err";
  const pid_t pid = fork();
  if (pid == 0) {
    const int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, STDOUT_FILENO);
    dup2(err, STDERR_FILENO);
    const int null = open("/dev/null", O_RDONLY);
    dup2(null, STDIN_FILENO);
    std::vector<char*> args;
    for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  ProcessResult result;
  int status = 0;
  while (true) {
    const pid_t done = waitpid(pid, &status, signal_when && !result.signal_sent ? WNOHANG : 0);
    if (done == pid) break;
    if (read_text(err_path).find(signal_when->stderr_contains) != std::string::npos) {
      kill(pid, signal_when->signal);
      result.signal_sent = true;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = read_text(out_path);
  result.err = read_text(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return result;
}

}  // namespace uavgeo::testing
