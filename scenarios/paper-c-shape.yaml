name: paper-c-shape
description: "Paper Fig. 4: 9 robots escape a C-shaped wall that opens towards them to reach (-22, 0)."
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
    target: [-22, 0]
    goal_radius: 2.0
    start:
      grid: {center: [0, 0], spacing: 2.0, columns: 3}
obstacles:
  - wall: {points: [[-6, 5], [-12, 5], [-12, -5], [-6, -5]], thickness: 0.4}
