#include "uavgeo/analysis/plotter.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <thread>

#include "uavgeo/montecarlo/interrupt.hpp"

extern char** environ;

namespace uavgeo {

int Plotter::run(const std::vector<std::string>& arguments) const {
  std::vector<std::string> words{python.string(), script.string()};
  words.insert(words.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  pid_t child = 0;
  if (posix_spawn(&child, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  // Polled: the stop signal's handler restarts a blocking waitpid (SA_RESTART).
  bool passed_on = false;
  while (true) {
    const pid_t waited = waitpid(child, &status, WNOHANG);
    if (waited == child) break;
    if (waited < 0 && errno != EINTR) return -1;
    if (!passed_on && stop.stop_requested()) {
      kill(child, stop.reason());
      passed_on = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string Plotter::draw(const std::vector<std::string>& arguments) const {
  const int status = run(arguments);
  if (status == 0) return {};
  if (stop.stop_requested()) {
    return "interrupted by " + signal_name(stop.reason()) +
           " while plotting; run the same command again to draw the plots: the finished campaigns are reused";
  }
  if (status < 0) return "cannot start " + python.string();
  return "the plotting script " + script.string() + " failed (status " + std::to_string(status) + ")";
}

std::string unsupported_figure_format(const std::vector<std::string>& formats) {
  if (formats.empty()) return "at least one figure format is needed";
  for (const std::string& format : formats)
    if (format != "png" && format != "pdf") return "unknown figure format '" + format + "' (png or pdf)";
  return {};
}

std::string comma_joined(const std::vector<std::string>& items) {
  std::string text;
  for (const std::string& item : items) text += (text.empty() ? "" : ",") + item;
  return text;
}

int Plotter::draw_mse_overlay(const std::vector<std::string>& campaign_files, const std::string& output) const {
  std::vector<std::string> arguments{"--overlay", output, "--files"};
  arguments.insert(arguments.end(), campaign_files.begin(), campaign_files.end());
  return run(arguments);
}

int Plotter::draw_path_overlay(const std::vector<std::string>& campaign_files, std::int64_t trial,
                               const std::string& output) const {
  std::vector<std::string> arguments{"--paths", output, "--trial", std::to_string(trial), "--files"};
  arguments.insert(arguments.end(), campaign_files.begin(), campaign_files.end());
  return run(arguments);
}

int Plotter::draw_trial(const std::string& campaign_file, std::int64_t trial, const std::string& output) const {
  return run({"--trial-figure", output, "--trial", std::to_string(trial), "--files", campaign_file});
}

}  // namespace uavgeo
