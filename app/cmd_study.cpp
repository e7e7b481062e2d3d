// uavgeo study STUDY.yaml --out DIR [--trials N] [--seed S] [--threads T] [--store summary|full]
//   [--formats png,pdf] [--slurm SHARDS]   (SPEC §16, §17)
// Wires the command line to core/study.hpp (the study file) and
// analysis/study.hpp (running and reporting it).
#include <cstdint>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <string>

#include "commands.hpp"
#include "output_paths.hpp"
#include "uavgeo/analysis/study.hpp"
#include "uavgeo/config/study.hpp"
#include "uavgeo/montecarlo/interrupt.hpp"

namespace uavgeo::cli {

namespace {

struct StudyArguments {
  std::string study;
  std::string out_dir;
  std::string trials;  // empty: the study file's, else StudyOptions'
  std::string seed;
  std::string threads = std::to_string(default_thread_count());
  std::string formats = "png";
  std::string store = std::string(to_string(StudyOptions{}.store));
  std::string plotter = UAVGEO_DEFAULT_PLOTTER;
  std::string slurm;  // shards per point; empty: run the study here
};

// `--slurm N`: the job array's files instead of a run (analysis/study.hpp).
int write_slurm_command(const Study& study, const StudyOptions& options, const std::string& shards_text) {
  const auto shards = parse_integer_option<std::int64_t>("study", "--slurm", shards_text, 1, kMaxTrials);
  if (!shards) return kExitBadInput;
  if (!Shard{.index = 0, .count = *shards}.fits(options.trials)) {
    std::cerr << "uavgeo study: error: --slurm " << *shards << ": a point's shards are at most its --trials "
              << options.trials << '\n';
    return kExitBadInput;
  }
  if (std::string problem = options.validate(); !problem.empty()) {
    std::cerr << "uavgeo study: error: " << problem << '\n';
    return kExitBadInput;
  }
  try {
    // The jobs run this very executable.
    const SlurmArrayOptions slurm{.shards = *shards, .executable = std::filesystem::read_symlink("/proc/self/exe")};
    const std::filesystem::path settings = write_slurm_array(study, options, slurm);
    std::cout << "uavgeo study " << study.name << ": a Slurm array of " << study.points.size() << " points x "
              << *shards << " shards = " << static_cast<std::int64_t>(study.points.size()) * *shards
              << " tasks, then a merge job that writes the study; submit it with\n  " << UAVGEO_SLURM_SCRIPT
              << " --settings " << settings.string() << " submit\n";
  } catch (const std::exception& e) {
    std::cerr << "uavgeo study: error: " << e.what() << '\n';
    return kExitFailure;
  }
  return kExitSuccess;
}

int run_study_command(const StudyArguments& arguments, const std::string& command_line) {
  const MpiSession mpi;
  StudyLoadResult loaded = load_study(arguments.study, kMaxTrials);
  if (mpi.is_root()) {
    for (const ConfigDiagnostic& diagnostic : loaded.errors) std::cerr << diagnostic.format() << '\n';
    for (const ConfigDiagnostic& diagnostic : loaded.warnings) std::cerr << diagnostic.format() << '\n';
  }
  if (!loaded.study) return kExitBadInput;
  const Study& study = *loaded.study;

  StudyOptions options;
  const auto integer = [&](const char* option, const std::string& text, auto from_file, auto fallback, auto minimum,
                           auto maximum) -> std::optional<decltype(fallback)> {
    if (text.empty()) return from_file.value_or(fallback);
    return parse_integer_option<decltype(fallback)>("study", option, text, minimum, maximum);
  };
  const auto trials = integer("--trials", arguments.trials, study.trials, options.trials, std::int64_t{1}, kMaxTrials);
  const auto seed = integer("--seed", arguments.seed, study.seed, options.seed, std::uint64_t{0},
                            std::numeric_limits<std::uint64_t>::max());
  const auto threads = parse_integer_option<int>("study", "--threads", arguments.threads, 1, kMaxThreads);
  if (!trials || !seed || !threads) return kExitBadInput;
  const std::filesystem::path out_dir = arguments.out_dir;
  const std::filesystem::path inputs[] = {study.file, study.base};
  if (!outputs_spare_inputs("study", {{"--out", out_dir / "study.csv"}, {"--out", out_dir / "report.txt"}},
                            inputs))
    return kExitBadInput;
  options.trials = *trials;
  options.seed = *seed;
  options.threads = *threads;
  options.store = store_mode_from_string(arguments.store).value_or(StudyOptions{}.store);
  options.out_dir = arguments.out_dir;
  options.plotter.script = arguments.plotter;
  options.formats = comma_separated(arguments.formats);
  options.command_line = command_line;
  options.progress = mpi.is_root() ? stderr : nullptr;
  if (!arguments.slurm.empty()) return mpi.is_root() ? write_slurm_command(study, options, arguments.slurm) : kExitSuccess;
  if (mpi.is_root()) {
    std::cerr << "uavgeo study " << study.name << ": " << study.points.size() << " points of " << study.base.string()
              << ", " << options.trials << " trials each, seed " << options.seed << '\n';
  }
  const InterruptScope interrupts;
  options.stop = interrupts.token();
  options.plotter.stop = options.stop;
  const StudyResult result = run_study(study, options, mpi);
  if (mpi.is_root() && result.status == CampaignStatus::completed) print_study_report(study, result.points, std::cout);
  report_outcome("study", result.status, result.message, mpi);
  return exit_status(result);
}

}  // namespace

void register_study(CLI::App& app, const std::string& command_line) {
  auto arguments = std::make_shared<StudyArguments>();
  CLI::App* command = app.add_subcommand(
      "study", "Run every point of a study (a base config and factors) as a campaign, then tabulate and plot them");
  command->add_option("study", arguments->study, "Study file (YAML): base config, factors, trials, seed")->required();
  command->add_option("--out", arguments->out_dir,
                      "Folder for study.csv, report.txt and plots/ (campaign files in DIR/points)")
      ->required();
  command->add_option("--trials", arguments->trials,
                      "Trials per point (1 to " + std::to_string(kMaxTrials) + "); default: the study file's, else " +
                          std::to_string(StudyOptions{}.trials))
      ->type_name("INT");
  command->add_option("--seed", arguments->seed,
                      "Seed of every point, 0 to 2^64-1; default: the study file's, else " +
                          std::to_string(StudyOptions{}.seed))
      ->type_name("UINT64");
  command->add_option("--threads", arguments->threads, "OpenMP threads per process (1 to " + std::to_string(kMaxThreads) + ")")
      ->type_name("INT")
      ->capture_default_str();
  command->add_option("--store", arguments->store,
                      "summary: the statistics' datasets; full: also trajectories and measurements (compare --paths)")
      ->check(CLI::IsMember(names_of(kStoreModeNames)))
      ->capture_default_str();
  command->add_option("--formats", arguments->formats, "Comma-separated plot formats: png, pdf")->capture_default_str();
  command->add_option("--plotter", arguments->plotter, "The plotting script")->capture_default_str();
  command->add_option("--slurm", arguments->slurm,
                      "Instead of running, write DIR/slurm/: a Slurm job array of every point in this many shards "
                      "(scripts/slurm-array.sh), whose last job writes the study")
      ->type_name("SHARDS");
  on_run(*command, [arguments, command_line] { return run_study_command(*arguments, command_line); });
}

}  // namespace uavgeo::cli
