name: crossing-groups
description: "Two groups of 9 whose straight paths cross at right angles around a central pillar."
version: 1
world: {dt: 0.03, duration: 120, seed: 0}
groups:
  - name: eastbound
    count: 9
    target: [22, 0]
    goal_radius: 2.0
    start:
      grid: {center: [-14, 0], spacing: 2.0, columns: 3}
  - name: northbound
    count: 9
    target: [0, 22]
    goal_radius: 2.0
    start:
      grid: {center: [0, -14], spacing: 2.0, columns: 3}
obstacles:
  - circle: {center: [0, 0], radius: 1.5}
  - box: {center: [6, 6], size: [2, 2], angle: 45}
