# KITTI raw (e.g. 2011_09_26_drive_0005_sync): Velodyne HDL-64E at 10 Hz and the OXTS RT3003 GPS/IMU,
# read from the raw folder layout (velodyne_points/, oxts/, calib_imu_to_velo.txt).
# The body frame is the OXTS/IMU frame (x forward, y left, z up).
sensors:
  lidars:
    - topic: /kitti/velo/pointcloud       # the name the KITTI reader gives the scans
      kind: spinning
      # KITTI publishes T_velo_imu (X_velo = R X_imu + T), the inverse direction of T_body_lidar.
      T_lidar_body:
        matrix: [ 9.999976e-01,  7.553071e-04, -2.035826e-03, -8.086759e-01,
                 -7.854027e-04,  9.998898e-01, -1.482298e-02,  3.195559e-01,
                  2.024406e-03,  1.482454e-02,  9.998881e-01, -7.997231e-01,
                  0, 0, 0, 1]
      time_offset: 0.0
      # KITTI raw scans carry no per-point time and are not motion-compensated: derive it from the
      # azimuth. The points of each ring run counter-clockwise (data README §1).
      time_field: none
      missing_time: azimuth
      spin_direction: ccw
      sweep_period: 0.1
      # KITTI's times name the forward-facing instant, the middle of the sweep; the KITTI reader cuts each
      # sweep behind the car and stamps the cloud at its start (file time - sweep_period / 2), so the clouds
      # it delivers are start-stamped.
      stamp_position: start
      min_range: 2.5                      # the car's roof and the sensor mount
      max_range: 120.0
      rings: 64
      # KITTI's Velodyne data (every drive, raw and odometry) has each ray 0.205 deg too low: an error of its
      # HDL-64E intrinsic calibration found by IMLS-SLAM (Deschaud, ICRA 2018) and corrected the same way by
      # CT-ICP and KISS-ICP. BENCHMARK.md "KITTI: where the error comes from" has the effect on frames 0-76.
      elevation_correction_deg: 0.205
  imu:
    topic: /kitti/oxts/imu
    rate_hz: 10.0                         # the sync product has one OXTS record per scan
    max_gap: 0.2
    # OXTS RT3003 (an INS-grade IMU, far better than a MEMS VN100).
    gyro_noise: 5.0e-4
    accel_noise: 5.0e-3
    gyro_bias_random_walk: 1.0e-5
    accel_bias_random_walk: 1.0e-4
  stamp_source: header
map:
  leaf_size: 0.1
  association:
    keep: finest                          # one factor per point: the finest passing scale (reference code)
loop:
  enabled: true                           # loop closure in slict_offline (--no-loop turns it off for one run)
