name: errors
base: ../fig7a.yaml
trials: 0
seed: "x"
unknown: 1
factors:
  - name: mix
    variants:
      - {name: a, set: {"uavs[9].sensors": [aoa], planer.beta_max: 3}}
      - {name: a, set: {}}
  - {key: sensors.aoa.sigma_deg, values: [-1, [2], 3, 3]}
  - {key: planner.beta_max, values: [1]}
  - {name: mix, variants: [{name: b, set: {planner.beta_max: 4}}]}
