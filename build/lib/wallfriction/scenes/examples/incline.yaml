# Grains on a rough incline of 25 degrees, written as a flat frictional floor under tilted
# gravity g = (sin 25, 0, -cos 25). Periodic along the slope (x) and across it (y).
gravity: [0.42262, 0.0, -0.90631]
periodic: {x: 10.0, y: 6.0}
grain_friction: 0.5
grains:
  lattice: {origin: [0.6, 0.6, 0.6], counts: [8, 5, 4], spacing: 1.2,
            diameter: {min: 0.9, max: 1.1}, jitter: 0.02, seed: 1}
planes:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1], friction: 0.5}
solver: {tol: 1.666e-4, max_sweeps: 500}
run: {dt: 2.0e-3, steps: 500, sample_every: 50}
