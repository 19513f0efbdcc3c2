# Thesis ch. 3: the 50 g ultralight quadrotor holds its position at 1 m over the floor scene for
# 60 s, flying on its own downward optical-flow estimate (AHRS + VO + per-axis KF), never on
# ground truth: `mavis fly scenarios/ultralight_hover.yaml --out runs/hover`. The vehicle starts
# in the air at rest at the hover point; the filter starts at that known pose.
name: ultralight_hover
duration_s: 60
seed: 1
scene: {generator: floor, seed: 1}
vehicles:
  - name: mav0
    type: quadrotor
    preset: ultralight_50g
    start: {position: [0, 0, 1.0], yaw_deg: 0, on_ground: false}
    sensors:
      cameras:
        - {name: cam0, preset: downward_160x120, rate_hz: 60, latency_s: 0.005,
           read_noise_sigma_dn: 1.5}
      sonar: {rate_hz: 25, noise_sigma_m: 0.01, max_range_m: 4}
      imu: {rate_hz: 200}
      ground_truth: {rate_hz: 200}
flight:
  mission: {type: hover, position: [0, 0], altitude_m: 1.0}
