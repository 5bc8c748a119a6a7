name: head-on-swap
description: "Two groups of 8 swap sides head-on through the gap between two boxes."
version: 1
world: {dt: 0.03, duration: 120, seed: 0}
groups:
  - name: west
    count: 8
    target: [16, 0]
    goal_radius: 2.0
    start:
      grid: {center: [-14, 0], spacing: 2.0, columns: 2}
  - name: east
    count: 8
    target: [-16, 0]
    goal_radius: 2.0
    start:
      grid: {center: [14, 0], spacing: 2.0, columns: 2}
obstacles:
  - box: {center: [0, 6], size: [3, 8], angle: 0}
  - box: {center: [0, -6], size: [3, 8], angle: 0}
