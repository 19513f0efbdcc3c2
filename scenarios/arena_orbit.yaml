# Target following (thesis ch. 5, issue 9): two ground robots (iRobot Create) circle the arena's
# textured cylinder while it walks a 0.3 m circle at 0.05 m/s (the orbit controller feeds the
# estimated target velocity forward, low-passed and capped at 0.06 m/s: see
# FollowOptions::DefaultOrbitOptions and tests/control/orbit_controller_test.cc). Each robot carries one 640x480 camera on a 1 m mast,
# looking to its left (the orbit centre side of a counter-clockwise orbit) and 12 deg down, so
# that the floor between robot and target is in view. The robots start 2.5 m from the target,
# 25 deg apart (set: 2.3 m and 40 deg), looking at it; their start poses are known (the map's
# metric frame). `mavis follow scenarios/arena_orbit.yaml` runs the loop on the estimates of one
# CoSlamSystem (pipelines/follow.h).
name: arena_orbit
duration_s: 45
seed: 1
scene: {file: scenes/arena_robots.yaml}
targets:
  - {name: target, mesh: target, path: circle, center: [0, 0], radius_m: 0.3, speed_mps: 0.05,
     height_m: 0.6}
vehicles:
  - name: robot1
    type: ground_robot
    preset: irobot_create
    start: {position: [-0.347, -2.415], yaw_deg: -15.0}   # 105 deg clockwise of the target's +x, tangent
    mesh: robot1_body
    T_body_mesh: {position: [0, 0, 0.125]}
    sensors:
      cameras:
        - name: cam0
          model: pinhole
          resolution: [640, 480]
          distortion_model: none
          intrinsics: [450, 450, 319.5, 239.5]
          rate_hz: 10
          T_body_sensor: {position: [0, 0.2, 1.0], rotation_rpy_deg: [-102, 0, 0]}   # left, 12 deg down
      ground_truth: {rate_hz: 100}
  - name: robot2
    type: ground_robot
    preset: irobot_create
    start: {position: [0.734, -2.462], yaw_deg: 10.0}     # 80 deg clockwise of the target's +x
    mesh: robot2_body
    T_body_mesh: {position: [0, 0, 0.125]}
    sensors:
      cameras:
        - name: cam0
          model: pinhole
          resolution: [640, 480]
          distortion_model: none
          intrinsics: [450, 450, 319.5, 239.5]
          rate_hz: 10
          T_body_sensor: {position: [0, 0.2, 1.0], rotation_rpy_deg: [-102, 0, 0]}
      ground_truth: {rate_hz: 100}
flight:
  estimator: coslam
  controller_input: estimate
  settle_s: 15            # the approach: from 2.5 m and 25 deg to the set range and spacing
  min_target_points: 10
  orbit: {set_range_m: 2.3, spacing_deg: 40, nominal_speed_mps: 0.3, max_speed_mps: 0.4,
          min_speed_mps: 0.2, half_fov_deg: 25, direction: ccw}
  # The target is the arena's 0.3 m cylinder: its centre lies a radius behind the points seen.
  coslam: {seed: 1, target_min_points: 3, max_missing_frames: 3, target_radius_m: 0.3,
           target_innovation_gate: 13.8}
