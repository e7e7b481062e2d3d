# Paper figure 7(a) with a turn-rate limit (SPEC §14): no heading turns more than
# 15 degrees per 30 s update (0.5 deg/s); all else as fig7a.yaml.
name: fig7a-turn15
uavs:
  - {position: [-45000, 25000], sensors: [aoa, scan]}
  - {position: [-42000, 30000], sensors: [aoa, scan]}
  - {position: [-44000, 33000], sensors: [aoa, scan]}
emitters:                     # localized in this order
  - {position: [0, 0], waypoints: 250}
  - {position: [-10000, 50000], waypoints: 250}
emitter_scan: {period_s: 2.0, direction: ccw}
sensors:
  aoa:  {sigma_deg: 2.5, reference_range: 50000, range_exponent: 1}
  scan: {sigma_s: 0.010, reference_range: 50000, range_exponent: 1}
measurements_per_waypoint: 1
platform: {speed: 30, update_interval: 30, max_turn_deg: 15}
planner:
  beta_max: 10
  beta_ramp_waypoints: 150
  min_range: 5000
  criterion: d_optimal
  fim: instantaneous
  gradient: analytic
threats:
  - {position: [-19000, 18000], kappa: 1000}
  - {position: [-25000, 2000], kappa: 1000}
