# The simulator's two-lidar rig: `slict_sim --second-lidar rosette` (tools/sim), a 16-ring spinning lidar at
# 10 Hz (lidar 0, as in sim.yaml), a Livox Mid-40-like rosette at 10 Hz looking forward and 10 deg down
# (lidar 1, frames half a sweep after lidar 0's) and a 200 Hz VN100-like IMU, default noise. The sensors are
# the calibration file slict_sim writes beside such a sequence (<out stem>.calib.yaml); tests/config checks
# that they agree.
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
    - topic: /lidar1/points
      kind: solid_state
      # Ry(+10 deg): the boresight (lidar x) 10 deg below body x; p_body = T_body_lidar p_lidar.
      T_body_lidar:
        translation: [0.15, 0, 0.2]
        rotation: [0, 0.08715574274765817, 0, 0.9961946980917455]
      time_offset: 0
      stamp_position: start
      time_field: offset_time               # Livox layout: uint32 ns from the header stamp
      time_unit: ns
      time_reference: relative
      missing_time: error
      spin_direction: ccw                   # unused: not spinning, and the cloud has times
      sweep_period: 0.1
      min_range: 0.5
      max_range: 100
      rings: 1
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
map:
  leaf_size: 0.1
  association:
    keep: finest                          # one factor per point: the finest passing scale (reference code)
loop:
  enabled: true                           # loop closure in slict_offline (--no-loop turns it off for one run)
  candidates:                             # as in sim.yaml: revisits and local ICP constraints 4 m back
    min_time_separation: 0
    min_path_separation: 4
    search_spacing: 3
  pose_graph:                             # as in sim.yaml: the IMU-aided odometry's rotation precision
    odometry_sigma_rotation_deg: 0.01
    odometry_sigma_rotation_deg_per_m: 0.005
