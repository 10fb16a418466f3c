# A small flat-bottomed silo: four frictional planes as sidewalls and a fixed bottom made of
# glued spheres on a grid, with a circular orifice of radius 1.6 d in its middle.
grain_friction: 0.5
grains:
  lattice: {origin: [0.7, 0.7, 1.5], counts: [6, 6, 8], spacing: 1.15,
            diameter: {min: 0.9, max: 1.1}, jitter: 0.02, seed: 2}
planes:
  - {name: left, point: [0, 0, 0], normal: [1, 0, 0], friction: 0.3}
  - {name: right, point: [7.6, 0, 0], normal: [-1, 0, 0], friction: 0.3}
  - {name: front, point: [0, 0, 0], normal: [0, 1, 0], friction: 0.3}
  - {name: back, point: [0, 7.6, 0], normal: [0, -1, 0], friction: 0.3}
walls:
  - name: bottom
    friction: 0.5
    spheres:
      layer: {origin: [0, 0, 0.0], size: [7.6, 7.6], diameter: 0.5, kind: grid,
              hole: {center: [3.8, 3.8], radius: 1.6}}
solver: {tol: 1.666e-4, max_sweeps: 500}
run: {dt: 2.0e-3, steps: 1000, sample_every: 100}
