# The metric world frame from AprilTag markers (issue 9, docs/coslam.md): the camera pair of
# arena_pair_static.yaml (two carriers orbiting the arena's centre at 5.5 m, 17 deg apart,
# looking at the centre) with three 0.6 m tag36h11 markers on boards behind the centre, 7 m
# from the cameras. `mavis sim scenarios/arena_pair_markers.yaml --out DIR` writes
# DIR/markers.yaml; `mavis coslam DIR --start-poses none --markers DIR/markers.yaml` maps up to
# scale and ends in the markers' world frame.
name: arena_pair_markers
duration_s: 8
seed: 1
scene:
  generator: arena
  seed: 1
  markers:   # three boards 1.5 m behind the centre, facing the cameras (east)
    - {id: 30, size_m: 0.6, position_world: [-1.5, -1.8, 1.0], facing_world: [1, 0, 0]}
    - {id: 31, size_m: 0.6, position_world: [-1.7, 0.2, 2.0], facing_world: [1, 0, 0]}
    - {id: 32, size_m: 0.6, position_world: [-1.5, 2.0, 1.2], facing_world: [1, 0, 0]}
targets:
  - {name: target, mesh: target, path: circle, center: [0, 0], radius_m: 0.8, speed_mps: 0.0,
     height_m: 0.6}
vehicles:
  - name: mav0
    type: kinematic
    trajectory:
      type: circle
      center_world: [0, 0, 1.3]
      radius_m: 5.5
      speed_mps: 0.44       # 0.08 rad/s around the centre
      ramp_s: 0
      start_angle_deg: -8.6
      yaw: face_center
      excitation: {amplitude_m: 0.05, yaw_amplitude_deg: 0, frequency_hz: 0.3}
    sensors:
      cameras:
        - name: cam0
          model: pinhole
          distortion_model: none
          resolution: [640, 480]
          intrinsics: [450, 450, 319.5, 239.5]
          rate_hz: 20
          T_body_sensor: {position: [0, 0, 0], rotation_rpy_deg: [-97, 0, -90]}
      ground_truth: {rate_hz: 100}
  - name: mav1
    type: kinematic
    trajectory:
      type: circle
      center_world: [0, 0, 1.3]
      radius_m: 5.5
      speed_mps: 0.44       # 0.08 rad/s around the centre
      ramp_s: 0
      start_angle_deg: 8.6
      yaw: face_center
      excitation: {amplitude_m: 0.05, yaw_amplitude_deg: 0, frequency_hz: 0.3}
    sensors:
      cameras:
        - name: cam0
          model: pinhole
          distortion_model: none
          resolution: [640, 480]
          intrinsics: [450, 450, 319.5, 239.5]
          rate_hz: 20
          T_body_sensor: {position: [0, 0, 0], rotation_rpy_deg: [-97, 0, -90]}
      ground_truth: {rate_hz: 100}
