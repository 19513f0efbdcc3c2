# The AR.Drone-2-like quadrotor of room_circle on a figure-eight through the middle of the
# room, heading along the path (forward motion and turns in both directions).
name: room_figure_eight
duration_s: 25
seed: 1
scene: {generator: room, seed: 1}
vehicles:
  - name: mav0
    type: quadrotor
    preset: ardrone2
    trajectory:
      type: figure_eight
      center_world: [0, -0.5, 1.4]
      half_width_m: 2.5
      half_depth_m: 1.5
      speed_mps: 0.8
      ramp_s: 2
      yaw: tangent
    sensors:
      cameras:
        - {name: cam0, preset: euroc_cam0, read_noise_sigma_dn: 1.0}
      imu: {rate_hz: 200}
      altimeter: {rate_hz: 50}
      navdata: {rate_hz: 200}
      ground_truth: {rate_hz: 200}
