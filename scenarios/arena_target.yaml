# Collaborative tracking (thesis ch. 5): the arena's textured cylinder walks a 2 m circle
# around the free centre at 0.5 m/s, watched by two ground robots (iRobot Create) and one
# AR.Drone-2-like quadrotor, each with a forward camera. Every vehicle is closed loop: the
# robots wait on the floor and the quadrotor holds in the air until a pipeline commands them.
# The scene file adds bodies to the vehicles, so their cameras see each other.
name: arena_target
duration_s: 15
seed: 1
scene: {file: scenes/arena_robots.yaml}
targets:
  - {name: target, mesh: target, path: circle, center: [0, 0], radius_m: 2.0, speed_mps: 0.5,
     height_m: 0.6}
vehicles:
  - name: robot1
    type: ground_robot
    preset: irobot_create
    start: {position: [-2.8, -2.0], yaw_deg: 35.5}      # facing the centre
    mesh: robot1_body
    T_body_mesh: {position: [0, 0, 0.125]}
    sensors:
      cameras:
        - name: cam0
          preset: front_640x360
          rate_hz: 10
          T_body_sensor: {position: [0.2, 0, 0.3], rotation_rpy_deg: [-90, 0, -90]}
      ground_truth: {rate_hz: 100}
  - name: robot2
    type: ground_robot
    preset: irobot_create
    start: {position: [2.8, -2.0], yaw_deg: 144.5}
    mesh: robot2_body
    T_body_mesh: {position: [0, 0, 0.125]}
    sensors:
      cameras:
        - name: cam0
          preset: front_640x360
          rate_hz: 10
          T_body_sensor: {position: [0.2, 0, 0.3], rotation_rpy_deg: [-90, 0, -90]}
      ground_truth: {rate_hz: 100}
  - name: mav0
    type: quadrotor
    preset: ardrone2
    start: {position: [-2.0, 2.4, 1.8], yaw_deg: -50.2, on_ground: false}
    mesh: mav_body
    sensors:
      cameras:
        - name: cam0
          preset: front_640x360
          rate_hz: 10
          T_body_sensor: {position: [0.25, 0, 0], rotation_rpy_deg: [-110, 0, -90]}   # 20 deg down
      imu: {rate_hz: 200}
      navdata: {rate_hz: 200}
      ground_truth: {rate_hz: 200}
