# The uavgeo executable: wires the layers to a command line; no logic of its own.
add_executable(uavgeo
  main.cpp
  cmd_validate.cpp
  cmd_campaign.cpp
  cmd_summary.cpp
  cmd_compare.cpp
  cmd_figures.cpp
  cmd_study.cpp
  cmd_replay.cpp
  cmd_merge.cpp
  cmd_report.cpp
)
target_link_libraries(uavgeo PRIVATE uavgeo::montecarlo uavgeo::analysis)
target_link_libraries(uavgeo PRIVATE uavgeo::core uavgeo::config CLI11::CLI11 uavgeo_build_flags)
# For `uavgeo --version`; the git revision is the one at configure time.
target_compile_definitions(uavgeo PRIVATE
  UAVGEO_VERSION="${PROJECT_VERSION}"
  UAVGEO_GIT_REVISION="${UAVGEO_GIT_REVISION}")
# Where `figures` and `compare` find the panel configs and the plotting script
# by default: the source tree this binary was built from.
target_compile_definitions(uavgeo PRIVATE
  UAVGEO_DEFAULT_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs"
  UAVGEO_DEFAULT_PLOTTER="${PROJECT_SOURCE_DIR}/analysis/python/plot_figures.py"
  UAVGEO_SLURM_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/slurm-array.sh")
