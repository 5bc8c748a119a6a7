name: swarm-100
description: "100 robots in a 10 x 10 block cross a field of boxes and cylinders to one wide goal."
version: 1
world: {dt: 0.03, duration: 180, seed: 0}
groups:
  - name: swarm
    count: 100
    target: [60, 0]
    goal_radius: 8.0
    start:
      grid: {center: [0, 0], spacing: 2.0, columns: 10}
obstacles:
  - box: {center: [20, 6], size: [2, 6], angle: 20}
  - box: {center: [20, -8], size: [2, 6], angle: -20}
  - circle: {center: [28, 0], radius: 2.0}
  - circle: {center: [34, 10], radius: 1.5}
  - circle: {center: [34, -10], radius: 1.5}
  - box: {center: [42, 2], size: [3, 3], angle: 0}
