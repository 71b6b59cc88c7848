# NTU VIRAL (Nguyen et al., IJRR 2022; ntu-aris.github.io/ntu_viral_dataset): a UAV with two Ouster
# OS1-16 gen 1 lidars at 10 Hz, one horizontal and one vertical, and a VectorNav VN100 IMU at 385 Hz.
# Topics and rates: the dataset's "Sensors & Usage" page (ntu-aris/ntu_viral_dataset, sensors_and_usage.md).
# The body frame is the VN100 frame ("the frame of reference attached to this sensor is considered the body
# frame of the whole setup", same page).
# Ground truth (/leica/pose/relative) is the position of the Leica prism, not of the body: the dataset's
# evaluation tutorial (evaluation_tutorial.md, ntu-aris/viral_eval trans_B2prism.csv) gives the prism at
# (-0.293656, -0.012288, -0.273095) m in the body frame; compare p_body + R_world_body * that offset.
sensors:
  lidars:
    - topic: /os1_cloud_node1/points      # horizontal
      kind: spinning
      # T_body_lidar (p_body = T p_lidar), the direction the dataset's lidar_horz.yaml (T_Body_Lidar)
      # publishes; the original SLICT's config/ntuviral.yaml (lidar_extr, "transform of coordinates in
      # lidar's frame to body") has the same values.
      T_body_lidar:
        translation: [-0.050, 0.000, 0.055]
        rotation: [0, 0, 0, 1]
      # The lidars and the VN100 share one clock (SLICT's lidar_extr entry (4,3), its time offset, is 0).
      time_offset: 0
      # NTU VIRAL's Ouster driver stamps the header at the END of the sweep (SLICT's ntuviral.yaml sets
      # lidar_extr entry (4,4) to 0: "stamp is at ... end (0.000) of scan"), while t (uint32 ns) counts from
      # the sweep's first point (SLICT's MergeLidar: point time = t + header - 0.1 s). Hence end + sweep_start.
      stamp_position: end
      time_field: t
      time_unit: ns
      time_reference: sweep_start
      missing_time: error
      spin_direction: cw                  # OS1s spin clockwise seen from above (measured in tests/config)
      sweep_period: 0.1                   # 1024 x 10 Hz mode (16 x 1024 points per scan, sensors_and_usage.md)
      min_range: 0.5                      # SLICT's ntuviral.yaml min_range
      max_range: 120.0                    # OS1 gen 1 range
      rings: 16
    - topic: /os1_cloud_node2/points      # vertical
      kind: spinning
      # T_body_lidar from the dataset's lidar_vert.yaml (T_Body_Lidar): the lidar's z axis along body y,
      # its x axis along body -x, 0.55 m behind the IMU. SLICT's ntuviral.yaml has the same rotation and
      # x, y but z = 0.090 m; we keep the dataset's 0.050 m.
      T_body_lidar:
        matrix: [-1, 0, 0, -0.550,
                  0, 0, 1,  0.030,
                  0, 1, 0,  0.050,
                  0, 0, 0,  1]
      time_offset: 0
      stamp_position: end
      time_field: t
      time_unit: ns
      time_reference: sweep_start
      missing_time: error
      spin_direction: cw
      sweep_period: 0.1
      min_range: 0.5
      max_range: 120.0
      rings: 16
  imu:
    topic: /imu/imu
    rate_hz: 385.0
    max_gap: 0.05
    accel_in_g: false                     # sensor_msgs/Imu in m/s^2
    # The dataset's imu_v100.yaml: gyro_std 0.00367396706572, accel_std 0.0365432018302,
    # gyro_rw 2.66e-05, accel_rw 0.000433. We read the *_std values as per-sample standard deviations at
    # 385 Hz (density = std / sqrt(385), which is the VN100 datasheet's order) and the *_rw values as
    # random-walk densities.
    gyro_noise: 1.8724e-4                 # rad/s/sqrt(Hz)
    accel_noise: 1.8624e-3                # m/s^2/sqrt(Hz)
    gyro_bias_random_walk: 2.66e-5        # rad/s^2/sqrt(Hz)
    accel_bias_random_walk: 4.33e-4       # m/s^3/sqrt(Hz)
    gravity: 9.81007                      # SLICT's ntuviral.yaml GRAV
  primary_lidar: 0                        # the horizontal lidar's scans drive the window
  stamp_source: header
odometry:
  states_per_scan: 4                      # SLICT's ntuviral.yaml N_SUB_SEG (the paper: 4 states per scan on NTU VIRAL)
  keyframes:
    min_distance: 2.0                     # SLICT's kf_min_dis
    min_angle_deg: 10                     # SLICT's kf_min_angle
map:
  leaf_size: 0.05                         # SLICT's leaf_size (the reference value)
  association:
    keep: finest                          # one factor per point: the finest passing scale (reference code)
loop:
  enabled: true                           # loop closure in slict_offline (--no-loop turns it off for one run)
