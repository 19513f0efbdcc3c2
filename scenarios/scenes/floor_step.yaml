# The floor scene with a 20 cm step: a 1.2 x 3 m textured platform, 0.2 m high, across the x axis
# at x = 0 (from x = -0.6 to 0.6), for sonar floor-step tests (scenarios/ultralight_floor_step.yaml).
name: floor_step
base: {generator: floor, seed: 1}
textures:
  - {name: platform_top, kind: noise, seed: 21, size_m: [3, 3], texels_per_metre: 160}
materials:
  - {name: platform, texture: platform_top, albedo: [0.9, 0.85, 0.8]}
meshes:
  - {name: step_platform, primitive: box, size: [1.2, 3.0, 0.2], material: platform,
     position: [0, 0, 0.1]}
