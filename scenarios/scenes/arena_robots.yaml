# The arena of arena_target.yaml with bodies for its vehicles, so that each robot's camera sees
# the others: two iRobot-Create-sized cylinders and a quadrotor-sized box, all moving meshes
# placed by the world at the vehicles' poses (their poses here are irrelevant).
name: arena_robots
base: {generator: arena, seed: 1}
textures:
  - {name: robot_shell, kind: noise, seed: 11, size_m: [1.1, 0.3], texels_per_metre: 256}
  - {name: drone_shell, kind: poster, seed: 12, size_m: [0.5, 0.5], texels_per_metre: 256}
materials:
  - {name: robot_grey, texture: robot_shell, albedo: [0.75, 0.8, 0.9]}
  - {name: drone_red, texture: drone_shell, albedo: [1.0, 0.55, 0.5]}
meshes:
  - {name: robot1_body, primitive: cylinder, radius: 0.17, height: 0.25, material: robot_grey,
     moving: true}
  - {name: robot2_body, primitive: cylinder, radius: 0.17, height: 0.25, material: robot_grey,
     moving: true}
  - {name: mav_body, primitive: box, size: [0.45, 0.45, 0.12], material: drone_red, moving: true}
