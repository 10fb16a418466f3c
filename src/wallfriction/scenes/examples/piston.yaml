# Uniaxial compression: a loose lattice of grains in a box of four frictional sidewall planes on
# a floor plane, under a lid. The lid is a rigid plate free along z (mass 20 m and a load of
# 30 m g) whose underside is a flat face: a plane that is a face of the wall (planes[].wall),
# so that the grains push the plate through it (the wall-plane contact kind, docs/engine.md).
# The plate's spheres lie above the face and touch nothing. After 10 time units (the run) the
# plate is at rest and its face carries 50.0 m g; the floor carries 191 of the 202 m g above
# it and the frictional sidewalls the rest (run-scene, 2026-12-17).
grain_friction: 0.5
grains:
  lattice: {origin: [0.7, 0.7, 0.7], counts: [5, 5, 6], spacing: 1.15,
            diameter: {min: 0.9, max: 1.1}, jitter: 0.02, seed: 7}
planes:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1], friction: 0.3}
  - {name: left, point: [0, 0, 0], normal: [1, 0, 0], friction: 0.3}
  - {name: right, point: [6.4, 0, 0], normal: [-1, 0, 0], friction: 0.3}
  - {name: front, point: [0, 0, 0], normal: [0, 1, 0], friction: 0.3}
  - {name: back, point: [0, 6.4, 0], normal: [0, -1, 0], friction: 0.3}
  - {name: lid_face, point: [0, 0, 7.1], normal: [0, 0, -1], friction: 0.3, wall: lid}
walls:
  - name: lid
    friction: 0.3
    spheres: {layer: {origin: [0, 0, 7.6], size: [6.4, 6.4], diameter: 1.0, kind: grid}}
    motion: {x: fixed, y: fixed, z: free}
    mass: 20.0
    force: [0, 0, -30.0]
solver: {tol: 1.666e-4, max_sweeps: 1000}
run: {dt: 2.0e-3, steps: 5000, sample_every: 500}
