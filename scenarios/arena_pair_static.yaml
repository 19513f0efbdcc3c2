# Collaborative SLAM against single-camera SLAM on the same recorded flight (issue 9,
# docs/coslam_dataset.md): two kinematic camera carriers (mav0, mav1) orbit the arena's centre
# at 5.5 m and 1.3 m height, 17 deg apart, each with one 640x480 pinhole camera (f = 450 px,
# 20 Hz) looking at the centre, 7 deg down; the target cylinder stands still (speed 0).
# Scripted trajectories, so the static and the dynamic version replay the same camera motion.
# `mavis sim scenarios/arena_pair_static.yaml --out DIR`, then `mavis coslam DIR` and
# `mavis slam DIR --mav mav0` (and mav1).
name: arena_pair_static
duration_s: 8
seed: 1
scene: {generator: arena, seed: 1}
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
