# Closed loop: the 50 g ultralight waits in the air at 1 m over the floor scene, holding its
# place until a pipeline (the optical-flow VO hover loop) sends commands. Sensors as in
# floor_lawnmower.
name: floor_hover
duration_s: 20
seed: 1
scene: {generator: floor, seed: 1}
vehicles:
  - name: mav0
    type: quadrotor
    preset: ultralight_50g
    start: {position: [0, 0, 1.0], yaw_deg: 0, on_ground: false}
    sensors:
      cameras:
        - {name: cam0, preset: downward_160x120, rate_hz: 60, read_noise_sigma_dn: 1.5}
      sonar: {rate_hz: 25, noise_sigma_m: 0.01, max_range_m: 4}
      imu: {rate_hz: 200}
      ground_truth: {rate_hz: 200}
