# Which sensor mix is best on panel 7(a), by how much, and how does each
# scale with the AOA noise? Every point runs with the same seed, so points
# that differ in one factor pair trial by trial (SPEC §15-16).
#   uavgeo study configs/studies/sensor-mix-vs-sigma.yaml --out out/study-mix
name: sensor-mix-vs-sigma
base: ../fig7a.yaml
trials: 300
seed: 1
factors:
  - name: mix
    variants:
      - {name: aoa_only,  set: {"uavs[0].sensors": [aoa],  "uavs[1].sensors": [aoa],  "uavs[2].sensors": [aoa]}}
      - {name: scan_only, set: {"uavs[0].sensors": [scan], "uavs[1].sensors": [scan], "uavs[2].sensors": [scan]}}
      - {name: hybrid,    set: {"uavs[0].sensors": [aoa, scan], "uavs[1].sensors": [aoa, scan], "uavs[2].sensors": [aoa, scan]}}
  - {key: sensors.aoa.sigma_deg, name: aoa_sigma_deg, values: [1.0, 2.5, 5.0]}
