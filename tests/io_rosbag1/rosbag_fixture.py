#!/usr/bin/python3
"""Independent ROS 1 bag writer and checker for slict's rosbag1 tests, using Debian's python3-rosbag.

  rosbag_fixture.py write OUT COMPRESSION [--unclosed | --open-chunk]
                                                         writes the fixture bag (none, bz2 or lz4)
  rosbag_fixture.py check IN COMPRESSION                 checks a bag slict wrote; exit 1 on any mismatch

The fixture values are formulas of the message index; fixture_values.hpp in this folder has the same ones.
--unclosed leaves the bag as a recorder killed before close() would: chunks on disk, no index.
--open-chunk copies it while a chunk is still open: that chunk's header says 0 bytes, and its
records (uncompressed) or its partial compressed stream follow.
"""
import shutil
import struct
import sys

import rosbag
import rospy
from sensor_msgs.msg import Imu, PointCloud2, PointField

BASE_NS = 1700000000 * 10**9 + 123456789
N_IMU = 200
IMU_PERIOD_NS = 5000000
IMU_LOG_DELAY_NS = 250000
N_CLOUD = 20
CLOUD_PERIOD_NS = 100000000
CLOUD_LOG_DELAY_NS = 2000000
POINT_STEP = 24


def stamp(ns):
    return rospy.Time(ns // 10**9, ns % 10**9)


def imu_values(i):
    return {
        'orientation': [i / 1024.0, -i / 2048.0, 0.25, 0.5],
        'angular_velocity': [i * 0.5, -i * 0.25, 1.0 + i],
        'linear_acceleration': [9.8125, i * 0.125, -float(i)],
        'orientation_covariance': [k * 0.5 + i for k in range(9)],
        'angular_velocity_covariance': [k * 0.25 - i for k in range(9)],
        'linear_acceleration_covariance': [k * 2.0 + i * 0.5 for k in range(9)],
    }


def make_imu(i):
    m = Imu()
    m.header.seq = i
    m.header.stamp = stamp(BASE_NS + i * IMU_PERIOD_NS)
    m.header.frame_id = 'imu_link'
    v = imu_values(i)
    (m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w) = v['orientation']
    (m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z) = v['angular_velocity']
    (m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z) = v['linear_acceleration']
    m.orientation_covariance = v['orientation_covariance']
    m.angular_velocity_covariance = v['angular_velocity_covariance']
    m.linear_acceleration_covariance = v['linear_acceleration_covariance']
    return m


def cloud_point(j, p):
    """x y z intensity (float32), ring (uint16), 2 pad bytes, t (float32)"""
    return struct.pack('<ffffHxxf', j + p * 0.25, -p * 0.5, 1.5, float(p % 256), p % 16, p * 1e-4)


def make_cloud(j):
    m = PointCloud2()
    m.header.seq = j
    m.header.stamp = stamp(BASE_NS + j * CLOUD_PERIOD_NS)
    m.header.frame_id = 'velodyne'
    m.height = 1
    m.width = 64 + j
    m.fields = [PointField('x', 0, PointField.FLOAT32, 1), PointField('y', 4, PointField.FLOAT32, 1),
                PointField('z', 8, PointField.FLOAT32, 1), PointField('intensity', 12, PointField.FLOAT32, 1),
                PointField('ring', 16, PointField.UINT16, 1), PointField('t', 20, PointField.FLOAT32, 1)]
    m.is_bigendian = False
    m.point_step = POINT_STEP
    m.row_step = POINT_STEP * m.width
    m.data = b''.join(cloud_point(j, p) for p in range(m.width))
    m.is_dense = True
    return m


def write(path, compression, unclosed, open_chunk):
    out = path + '.open' if unclosed or open_chunk else path
    bag = rosbag.Bag(out, 'w', compression=compression, chunk_threshold=8192)
    # All IMU messages first, then all clouds: chunks overlap in time, so readers must merge them.
    for i in range(N_IMU):
        bag.write('/imu', make_imu(i), stamp(BASE_NS + i * IMU_PERIOD_NS + IMU_LOG_DELAY_NS))
    for j in range(N_CLOUD):
        bag.write('/points', make_cloud(j), stamp(BASE_NS + j * CLOUD_PERIOD_NS + CLOUD_LOG_DELAY_NS))
    if unclosed:
        bag.flush()  # the chunks are on disk; the index is written only by close()
        shutil.copyfile(out, path)
    if open_chunk:
        bag._file.flush()  # what the file holds mid-chunk; the chunk is closed only by flush() or close()
        shutil.copyfile(out, path)
    bag.close()


def fail(message):
    print('rosbag_fixture check: ' + message)
    sys.exit(1)


def check_equal(what, got, expected):
    if got != expected:
        fail('%s: got %r, expected %r' % (what, got, expected))


def check_imu(i, m, t):
    check_equal('imu %d log time' % i, t.to_nsec(), BASE_NS + i * IMU_PERIOD_NS + IMU_LOG_DELAY_NS)
    check_equal('imu %d stamp' % i, m.header.stamp.to_nsec(), BASE_NS + i * IMU_PERIOD_NS)
    check_equal('imu %d seq' % i, m.header.seq, i)
    check_equal('imu %d frame_id' % i, m.header.frame_id, 'imu_link')
    v = imu_values(i)
    o, w, a = m.orientation, m.angular_velocity, m.linear_acceleration
    check_equal('imu %d orientation' % i, [o.x, o.y, o.z, o.w], v['orientation'])
    check_equal('imu %d angular_velocity' % i, [w.x, w.y, w.z], v['angular_velocity'])
    check_equal('imu %d linear_acceleration' % i, [a.x, a.y, a.z], v['linear_acceleration'])
    for key in ('orientation_covariance', 'angular_velocity_covariance', 'linear_acceleration_covariance'):
        check_equal('imu %d %s' % (i, key), list(getattr(m, key)), v[key])


def check_cloud(j, m, t):
    expected = make_cloud(j)
    check_equal('cloud %d log time' % j, t.to_nsec(), BASE_NS + j * CLOUD_PERIOD_NS + CLOUD_LOG_DELAY_NS)
    check_equal('cloud %d stamp' % j, m.header.stamp.to_nsec(), expected.header.stamp.to_nsec())
    for key in ('height', 'width', 'is_bigendian', 'point_step', 'row_step', 'data', 'is_dense'):
        check_equal('cloud %d %s' % (j, key), getattr(m, key), getattr(expected, key))
    check_equal('cloud %d frame_id' % j, m.header.frame_id, 'velodyne')
    check_equal('cloud %d fields' % j, [(f.name, f.offset, f.datatype, f.count) for f in m.fields],
                [(f.name, f.offset, f.datatype, f.count) for f in expected.fields])


def check(path, compression):
    bag = rosbag.Bag(path, 'r')
    info = bag.get_type_and_topic_info()
    check_equal('topics', sorted(info.topics.keys()), ['/imu', '/points'])
    check_equal('/imu type', info.topics['/imu'].msg_type, 'sensor_msgs/Imu')
    check_equal('/points type', info.topics['/points'].msg_type, 'sensor_msgs/PointCloud2')
    check_equal('/imu count', info.topics['/imu'].message_count, N_IMU)
    check_equal('/points count', info.topics['/points'].message_count, N_CLOUD)
    check_equal('compression', bag.get_compression_info().compression, compression)
    imu_seen, cloud_seen, last_t = 0, 0, -1
    for topic, m, t in bag.read_messages():
        if t.to_nsec() < last_t:
            fail('messages out of time order at %d ns' % t.to_nsec())
        last_t = t.to_nsec()
        if topic == '/imu':
            check_imu(imu_seen, m, t)
            imu_seen += 1
        else:
            check_cloud(cloud_seen, m, t)
            cloud_seen += 1
    check_equal('imu messages read', imu_seen, N_IMU)
    check_equal('cloud messages read', cloud_seen, N_CLOUD)
    bag.close()
    print('rosbag_fixture check: %s ok (%d imu, %d clouds, %s)' % (path, imu_seen, cloud_seen, compression))


def main(argv):
    if len(argv) >= 3 and argv[0] == 'write':
        write(argv[1], argv[2], '--unclosed' in argv[3:], '--open-chunk' in argv[3:])
    elif len(argv) == 3 and argv[0] == 'check':
        check(argv[1], argv[2])
    else:
        print(__doc__)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
