# The simulator's default sensors (slict_sim, one 16-ring spinning lidar at 10 Hz, a 200 Hz VN100-like IMU).
# The same values as the calibration file slict_sim writes beside each sequence.
sensors:
  lidars:
    - topic: /lidar0/points
      kind: spinning
      T_body_lidar:
        translation: [0.05, 0, 0.12]
        rotation: [0, 0, 0, 1]
      time_offset: 0
      stamp_position: start
      time_field: t
      time_unit: ns
      time_reference: relative
      missing_time: error
      spin_direction: ccw
      sweep_period: 0.1
      min_range: 0.5
      max_range: 100
      rings: 16
  imu:
    topic: /imu/data
    T_body_imu:
      translation: [0, 0, 0]
      rotation: [0, 0, 0, 1]
    time_offset: 0
    rate_hz: 200
    accel_in_g: false
    max_gap: 0.1
    gyro_noise: 0.00017
    accel_noise: 0.002
    gyro_bias_random_walk: 1e-05
    accel_bias_random_walk: 1e-04
    gravity: 9.80665
  primary_lidar: 0
  stamp_source: header
odometry:
  keyframes:
    # A keyframe at least every second of driving. Keyframes are made by distance to the nearest ones, so a
    # revisit made none and the loop closer, which searches keyframes, saw the first revisit only at the
    # 10 s bound: the odometry had by then locked onto the old map and the lap's drift stayed in the graph.
    max_interval: 1
map:
  leaf_size: 0.1
  association:
    keep: finest                          # one factor per point: the finest passing scale (reference code)
loop:
  enabled: true                           # loop closure in slict_offline (--no-loop turns it off for one run)
  candidates:
    # Besides revisits, each searched keyframe is registered against the keyframes 4 m or more back along
    # its path: local ICP constraints in the pose graph, which fix the odometry's along-track scale errors
    # (BENCHMARK.md "Loop closure"). A search every 3 m of path bounds the ICP cost. Up to three candidates
    # within 25 m, 12 m of path apart, are registered and up to two kept: a revisit is no longer crowded out
    # by the nearer local candidate.
    min_time_separation: 0
    min_path_separation: 4
    search_spacing: 3
    max_distance: 25
    k_nearest: 60
    candidate_spacing: 12
    max_registrations: 3
    max_loops: 2
  pose_graph:
    # The IMU-aided odometry's rotation between keyframes is good to ~0.01 deg (gravity fixes the tilt): the
    # library's looser default lets ICP rotation errors tilt the graph (z errors of several cm).
    odometry_sigma_rotation_deg: 0.01
    odometry_sigma_rotation_deg_per_m: 0.005
    # Loop rotations clamped at 0.03 deg instead of with the translation (1.7 deg): a revisit then measures
    # the pitch the odometry drifted by on the way, which the loop's translation alone cannot undo
    # (BENCHMARK.md "Loop closure": 0 and 0.015 deg measured too).
    loop_rotation_sigma_floor_deg: 0.03
