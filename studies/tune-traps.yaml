name: tune-traps
description: >
  The trapped and obstacle-near weights and the trap detector's thresholds, tuned on random trap
  layouts 0-4 of every family; judged on layouts 100-119 (never tuned on) and the paper's scenarios.
parameters:
  alpha_trapped: [0.3, 2.0]
  gamma_trapped: [1.0, 4.0]
  trap_time: [2.0, 8.0]
  trap_speed: [0.15, 0.6]
  escape_timeout: [15.0, 80.0]
  perp_gain: [3.0, 10.0]
  alpha_obstacle_near: [0.3, 1.2]
  gamma_obstacle_near: [0.8, 3.0]
train:
  traps: {families: [u, v, nested, room, comb, spiral], layouts: [0, 1, 2, 3, 4]}
  seeds: 1
held_out:
  traps: {families: [u, v, nested, room, comb, spiral], layouts: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111, 112, 113, 114, 115, 116, 117, 118, 119]}
  scenarios: [../scenarios/paper-wall.yaml, ../scenarios/paper-corridor.yaml, ../scenarios/paper-c-shape.yaml]
  overrides: {groups.*.start.jitter: 0.3}
  seeds: 1
trials: 40
batch: 4
sampler_seed: 0
