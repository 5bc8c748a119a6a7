name: paper-wall
description: "Paper Fig. 4: 9 robots cross a 12 m wall, then pass two cylinders, to reach (35, 0)."
version: 1
world:
  dt: 0.03
  duration: 120
  seed: 0
robot:
  radius: 0.25
  max_speed: 2.0
  vision_radius: 4.0
  rays: 32
groups:
  - name: swarm
    count: 9
    target: [35, 0]
    goal_radius: 2.0
    start:
      grid: {center: [0, 0], spacing: 2.0, columns: 3}
obstacles:
  - box: {center: [15, 0], size: [0.5, 12], angle: 0}
  - circle: {center: [24, 4], radius: 1.5}
  - circle: {center: [24, -4], radius: 1.5}
