// uavgeo validate CONFIG... [--set key=value]...: checks configs without
// running anything (SPEC §10).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"

namespace uavgeo::cli {

namespace {

struct ValidateOptions {
  std::vector<std::string> configs;
  std::vector<std::string> overrides;
};

// Warnings do not fail a config: they name values that are legal but
// probably not what was meant (docs/config.md).
int run_validate(const ValidateOptions& options) {
  int status = kExitSuccess;
  for (const std::string& path : options.configs) {
    const ConfigLoadResult result = load_mission_config(path, options.overrides);
    for (const auto* diagnostics : {&result.errors, &result.warnings}) {
      for (const ConfigDiagnostic& diagnostic : *diagnostics) std::cerr << diagnostic.format() << '\n';
    }
    if (result.ok()) {
      std::cout << config_source_name(path) << ": ok\n";
    } else {
      status = kExitBadInput;
    }
  }
  return status;
}

}  // namespace

void register_validate(CLI::App& app) {
  auto options = std::make_shared<ValidateOptions>();
  CLI::App* validate = app.add_subcommand(
      "validate", "Check mission configs and report every error and warning; exit 0 when all are valid, 2 otherwise");
  validate->add_option("config", options->configs, "Mission config files (YAML)")->required();
  add_set_option(*validate, options->overrides);
  on_run(*validate, [options] { return run_validate(*options); });
}

}  // namespace uavgeo::cli
