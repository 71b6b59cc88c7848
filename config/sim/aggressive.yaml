# slict_sim scenario 'aggressive' (ScenarioOptions, tools/sim/include/slict/sim/scenario.hpp); the same as --scenario aggressive.
# Run: slict_sim --scenario config/sim/aggressive.yaml --out aggressive.bag   (every key is listed; see --help)
name: aggressive
seed: 1
duration: 60.00000000000001
start_time_sec: 1700000000
world:
  kind: urban
  urban:
    blocks_x: 1
    blocks_y: 1
    block_size: 40
    street_width: 14
    building_height_min: 6
    building_height_max: 25
    gap_probability: 0.15
    pole_spacing: 15
    car_probability: 0.4
  forest:
    radius: 45
    route_radius: 16
    tree_density: 0.06
    rock_density: 0.02
    clearance: 1.8
    ground_amplitude: 0.6
  corridor:
    width: 2.4
    height: 2.8
    length: 0
    door_spacing: 0
    door_width: 0.9
    jamb_depth: 0.08
    jamb_width: 0.1
    lights: true
  ground_plane: true
  primitives:
    []
trajectory:
  platform: drone
  speed: 0
  height: 0
  still_time: 2
  lateral_accel: 0
  longitudinal_accel: 0
  corner_radius: 0
  motion_scale: 1
  lane_offset: 2
  waypoints: []
  closed: true
sensors:
  lidars:
    - topic: /lidar0/points
      frame_id: lidar0
      model: spinning
      T_body_lidar:
        translation: [0.05, 0, 0.12]
        rotation: [0, 0, 0, 1]
      time_offset: 0
      rate_hz: 10
      phase: 0
      rings: 16
      columns: 1024
      vertical_fov_min_deg: -16.6
      vertical_fov_max_deg: 16.6
      spin_direction: ccw
      rosette_fov_deg: 38.4
      point_rate: 1e+05
      lines: 1
      prism_hz_a: 121.57
      prism_hz_b: 77.73
      min_range: 0.5
      max_range: 100
      range_noise: 0.02
      dropout: 0.01
      layout: ouster
      stamp_position: start
  imu:
    topic: /imu/data
    frame_id: imu
    rate_hz: 400
    time_offset: 0
    gyro_noise: 0.00017
    accel_noise: 0.002
    gyro_bias_random_walk: 1e-05
    accel_bias_random_walk: 1e-04
    initial_gyro_bias: 0.001
    initial_accel_bias: 0.02
    gravity: 9.80665
