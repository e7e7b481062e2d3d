# How hard should the planner push? beta_max from 0 (threats only) to 40 on
# panel 7(a), each with the paper's 150-waypoint ramp.
#   uavgeo study configs/studies/beta-sweep.yaml --out out/study-beta
name: beta-sweep
base: ../fig7a.yaml
trials: 300
seed: 1
factors:
  - {key: planner.beta_max, values: [0, 5, 10, 20, 40]}
