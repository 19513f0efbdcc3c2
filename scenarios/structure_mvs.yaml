# Image capture for multi-view stereo of the house in the structure scene (thesis ch. 6 and
# Tables 6.2/6.3): 100 colour images at 640x368 with depth, from two quadrotors flying at the same
# time. mav0 orbits the house at 11 m radius and 4 m height facing it (61 images, the walls);
# mav1 flies a lawnmower 9 m above the ground with its camera 50 degrees down (39 images, the
# roof and the ground around). Poses come from the ground truth of the export.
name: structure_mvs
duration_s: 30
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
      speed_mps: 2.6
      ramp_s: 2
      start_angle_deg: -90
      yaw: face_center
    sensors:
      cameras:
        - name: cam0
          preset: front_640x360
          resolution: [640, 368]
          intrinsics: [320, 320, 319.5, 183.5]
          rate_hz: 2
          T_body_sensor: {position: [0.1, 0, 0], rotation_rpy_deg: [-105, 0, -90]}
          grey: false
          colour: true
          depth: true
      ground_truth: {rate_hz: 50}
  - name: mav1
    type: quadrotor
    preset: bebop2
    trajectory:
      type: lawnmower
      start_world: [-9.0, -9.0, 9.0]
      row_length_m: 18.0
      row_spacing_m: 6.0
      num_rows: 4
      speed_mps: 2.6
      yaw_deg: 0
    sensors:
      cameras:
        - name: cam0
          preset: front_640x360
          resolution: [640, 368]
          intrinsics: [320, 320, 319.5, 183.5]
          rate_hz: 1.27
          T_body_sensor: {position: [0.1, 0, 0], rotation_rpy_deg: [-140, 0, -90]}
          grey: false
          colour: true
          depth: true
      ground_truth: {rate_hz: 50}
