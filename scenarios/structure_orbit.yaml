# A Bebop-2-like quadrotor orbiting the house of the structure scene at 11 m and 4 m height,
# always facing it, with a 640x360 colour camera tilted 15 degrees down at 5 Hz and its depth
# (for reconstruction and coverage, thesis ch. 6). One orbit and a bit.
name: structure_orbit
duration_s: 40
seed: 1
scene: {generator: structure, seed: 1}
vehicles:
  - name: mav0
    type: quadrotor
    preset: bebop2
    trajectory:
      type: circle
      center_world: [0, 0, 4.0]
      radius_m: 11.0
      speed_mps: 2.0
      ramp_s: 3
      start_angle_deg: -90
      yaw: face_center
    sensors:
      cameras:
        - name: cam0
          preset: front_640x360
          rate_hz: 5
          T_body_sensor: {position: [0.1, 0, 0], rotation_rpy_deg: [-105, 0, -90]}
          grey: false
          colour: true
          depth: true
      imu: {rate_hz: 200}
      altimeter: {rate_hz: 50}
      ground_truth: {rate_hz: 200}
