# TDOA on every UAV.
# The paper scenario (SPEC §7) with another sensor mix (SPEC §13): beta_max 10,
# threats with kappa 1 km, as the paper's panels (a) of figures 5-7.
name: mix-tdoa
uavs:
  - {position: [-45000, 25000], sensors: [tdoa], heading_deg: 0}
  - {position: [-42000, 30000], sensors: [tdoa], heading_deg: 0}
  - {position: [-44000, 33000], sensors: [tdoa], heading_deg: 0}
emitters:                     # localized in this order
  - {position: [0, 0], waypoints: 250}
  - {position: [-10000, 50000], waypoints: 250}
emitter_scan: {period_s: 2.0, direction: ccw}
emitter_carrier_hz: 1.0e9
sensors:
  aoa:  {sigma_deg: 2.5, reference_range: 50000, range_exponent: 1}
  scan: {sigma_s: 0.010, reference_range: 50000, range_exponent: 1}
  tdoa: {sigma_s: 2.0e-8, reference_range: 50000, range_exponent: 1}
  fdoa: {sigma_hz: 1.0, reference_range: 50000, range_exponent: 1}
measurements_per_waypoint: 1
platform: {speed: 30, update_interval: 30}
planner:
  beta_max: 10
  beta_ramp_waypoints: 150
  min_range: 5000
  fim: instantaneous
  gradient: analytic
threats:
  - {position: [-19000, 18000], kappa: 1000}
  - {position: [-25000, 2000], kappa: 1000}
