# The paper-claims study: `swarmnav study` (or `swarmnav sweep studies/paper-claims.yaml --out DIR`).
# Paths are relative to this file's folder.
name: paper-claims
description: >-
  What each part of the paper's method buys: the full controller, the classic potential
  field, and the full controller minus one part at a time, on the paper's three scenarios
  and the trap scenarios, with jittered starts.
scenarios:
  - ../scenarios/paper-wall.yaml
  - ../scenarios/paper-corridor.yaml
  - ../scenarios/paper-c-shape.yaml
  - ../scenarios/u-trap.yaml
  - ../scenarios/wall-door.yaml
  - ../scenarios/zigzag-traps.yaml
seeds: 50
overrides:
  groups.*.start.jitter: 0.3        # every group of every scenario, seeded by world.seed
variants:
  full: {}
  # the paper's controller with clustering, F_perp, F_g and priority off (a classic potential field)
  potential_field: {controller.use_clustering: false, controller.use_perpendicular: false, controller.use_gyroscopic: false, controller.use_priority: false, controller.use_sensed_map: false}
  no_clustering: {controller.use_clustering: false}
  no_perpendicular: {controller.use_perpendicular: false}
  no_gyroscopic: {controller.use_gyroscopic: false}
  no_priority: {controller.use_priority: false}
