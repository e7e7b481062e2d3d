# How does the final RMSE scale with the AOA noise? AOA-only UAVs on panel
# 7(a)'s geometry; σ(d) grows with range, so the RMSE should scale with
# sigma_deg about linearly while the estimator stays efficient.
#   uavgeo study configs/studies/aoa-sigma.yaml --out out/study-sigma
name: aoa-sigma
base: ../fig6a.yaml
trials: 300
seed: 1
factors:
  - {key: sensors.aoa.sigma_deg, name: aoa_sigma_deg, values: [0.5, 1.0, 2.5, 5.0, 10.0]}
