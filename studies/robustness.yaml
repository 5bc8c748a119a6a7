# The robustness study: `swarmnav study --spec studies/robustness.yaml` (docs/robustness-study.md).
# Every noise kind at 5 levels, the first "none" (shared by every kind); every controller kind;
# holonomic against unicycle robots; the paper's scenarios with jittered starts and two families
# of random traps (a new trap per seed). Paths are relative to this file's folder.
name: robustness
description: >-
  Success against the level of each kind of sensor and actuation noise, for every controller
  kind, holonomic and unicycle robots, on the paper's scenarios and two random-trap families.
seeds: 20
scenarios:
  - ../scenarios/paper-wall.yaml
  - ../scenarios/paper-corridor.yaml
  - ../scenarios/paper-c-shape.yaml
trap_families: [u, room]
overrides:
  groups.0.start.jitter: 0.3       # the paper scenarios have one group each
controllers: [paper, potential_field, target_only]
kinematics: [holonomic, unicycle]
noise:
  ray_noise:                {key: sensing.ray_noise, levels: [0, 0.05, 0.1, 0.2, 0.4], unit: m}
  ray_dropout:              {key: sensing.ray_dropout, levels: [0, 0.1, 0.25, 0.5, 0.75]}
  ray_spurious:             {key: sensing.ray_spurious, levels: [0, 0.01, 0.03, 0.1, 0.3]}
  neighbour_position_noise: {key: sensing.neighbour_position_noise, levels: [0, 0.05, 0.1, 0.25, 0.5], unit: m}
  neighbour_miss:           {key: sensing.neighbour_miss, levels: [0, 0.1, 0.3, 0.5, 0.8]}
  latency:                  {key: sensing.latency_steps, levels: [0, 3, 10, 20, 40], unit: steps of 0.03 s}
  field_of_view:            {key: sensing.field_of_view, levels: [360, 270, 180, 120, 60], unit: degrees}
  self_position_noise:      {key: sensing.self_position_noise, levels: [0, 0.02, 0.05, 0.1, 0.2], unit: m}
  odometry_drift:           {key: sensing.odometry_drift, levels: [0, 0.02, 0.05, 0.1, 0.2], unit: m/√s}
  velocity_noise:           {key: actuation.velocity_noise, levels: [0, 0.05, 0.1, 0.2, 0.4], unit: m/s}
  actuation_lag:            {key: actuation.lag, levels: [0, 0.1, 0.25, 0.5, 1.0], unit: s}
