# Newer College (Ramezani et al., IROS 2020; ori-drs.github.io/newer-college-dataset): a handheld Ouster
# OS1-64 gen 1 at 10 Hz (1024 columns) with the Ouster's own IMU (ICM-20948, 100 Hz). The Realsense IMU
# of the rig is not time-synchronised with the lidar, so the Ouster IMU is the one to use (as the original
# SLICT's config/oxford.yaml, which is its Newer College file, and evalio's NewerCollege2020 do).
# The body frame is the Ouster IMU frame (os1_imu).
# Ground truth (registered_poses.csv) is of the rig's base frame: evalio gives
# T_imu_base = {rotation [0, 0, 0.38268, 0.92388] (45 deg about z), translation [0.035643, 0.089026, -0.021653]}.
sensors:
  lidars:
    - topic: /os1_cloud_node/points
      kind: spinning
      # T_body_lidar = T_imu_lidar (p_imu = T p_lidar), from the OS1 gen 1 frames the driver publishes:
      # lidar_to_sensor = {Rz(180 deg), (0, 0, 36.18) mm} and imu_to_sensor = {I, (6.253, -11.775, 7.645) mm},
      # so T_imu_lidar = inverse(imu_to_sensor) * lidar_to_sensor = {Rz(180 deg), (-6.253, 11.775, 28.535) mm}.
      # The original SLICT's oxford.yaml lidar_extr ("lidar's frame to body") is the same rounded to 0.1 mm:
      # diag(-1, -1, 1), (-0.0063, 0.0118, 0.0285).
      T_body_lidar:
        matrix: [-1,  0, 0, -0.006253,
                  0, -1, 0,  0.011775,
                  0,  0, 1,  0.028535,
                  0,  0, 0,  1]
      time_offset: 0                      # lidar and its IMU share the Ouster's clock
      # Start-stamped, t in uint32 ns from the sweep start (SLICT oxford.yaml lidar_extr (4,4) = 1: "stamp
      # is at beginning"; evalio: LidarStamp.Start, LidarPointStamp.Start). Checked on three real Newer
      # College sweeps in tests/config: times run 0 to 0.1 s from the first point.
      stamp_position: start
      time_field: t
      time_unit: ns
      time_reference: relative
      missing_time: error
      spin_direction: cw                  # measured on the same sweeps: azimuth falls with time
      sweep_period: 0.1
      min_range: 1.0                      # SLICT's oxford.yaml min_range (the operator holding the rig)
      max_range: 120.0                    # evalio's max_range
      rings: 64
  imu:
    topic: /os1_cloud_node/imu
    rate_hz: 100.0
    max_gap: 0.05
    accel_in_g: false                     # the os1 driver publishes m/s^2
    # ICM-20948 datasheet densities, as evalio's NewerCollege2020.imu_params (gyro 0.000261799 rad/s/sqrt(Hz)
    # = 0.015 deg/s/sqrt(Hz); its accel 0.000230 is the datasheet's 230 ug/sqrt(Hz) in g, here in m/s^2),
    # and evalio's bias random walks, one tenth of each.
    gyro_noise: 2.618e-4                  # rad/s/sqrt(Hz)
    accel_noise: 2.256e-3                 # m/s^2/sqrt(Hz)
    gyro_bias_random_walk: 2.618e-5       # rad/s^2/sqrt(Hz)
    accel_bias_random_walk: 2.256e-4      # m/s^3/sqrt(Hz)
    gravity: 9.81                         # evalio's gravity
  primary_lidar: 0
  stamp_source: header
map:
  leaf_size: 0.1                          # SLICT's oxford.yaml leaf_size
  association:
    keep: finest                          # one factor per point: the finest passing scale (reference code)
loop:
  enabled: true                           # loop closure in slict_offline (--no-loop turns it off for one run)
