# Thesis ch. 4: the AR.Drone 2 (`ardrone2` preset) flies a 2 x 2 m square at 0.4 m/s in the room on its own forward
# monocular SLAM, the drone EKF (navdata 200 Hz + SLAM poses through an estimated Sim(3), delay
# plan C) and the PID path follower (Table 4.1 gains in SI), never on ground truth. It takes off,
# flies the initialisation manoeuvre (hover, sideways and up for parallax, holds whose rest
# positions give the scale pairs of the ML estimator), then the path, and lands.
#   mavis fly scenarios/ardrone_square.yaml [--controller-input truth] [--plan A|B|C] [--seed N]
# Camera: 640x360, 90 deg across, 30 Hz, 75 ms from exposure to delivery.
name: ardrone_square
duration_s: 90
seed: 1
scene: {generator: room, seed: 1}
vehicles:
  - name: mav0
    type: quadrotor
    preset: ardrone2
    start: {position: [-1.0, -1.0, 0.0], yaw_deg: 0, on_ground: true}
    sensors:
      cameras:
        - {name: cam0, preset: front_640x360, rate_hz: 30, latency_s: 0.075,
           read_noise_sigma_dn: 1.0}
      navdata: {rate_hz: 200}
      ground_truth: {rate_hz: 200}
flight:
  estimator: slam
  altitude_m: 1.2
  control_rate_hz: 25
  plan: C
  path: {type: square, center: [0.0, 0.0], side_m: 2.0, speed_mps: 0.4, max_accel_mps2: 0.4,
         corner_radius_m: 0.3, end_hold_s: 2}

