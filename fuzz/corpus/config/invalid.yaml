name: x
uavs: []
emitters: [{position: [0, 0]}]
bogus_key: 1
planner: {beta_max: -1, min_range: .nan}
sensors: {aoa: {sigma_deg: 1e400}}
