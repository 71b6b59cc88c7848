#!/usr/bin/env python3
"""Bytes per topic and robot in an MCAP file written by slict_record (uncompressed chunks), and the rate over
the data's duration. The robot of a message: robot_id of slict_msgs/Keyframe and Correction; the frame prefix
robotN/ (slict_odometry --sensor-namespace /robotN) of the header frame id of nav_msgs/Odometry and of tf's first
transform, robot 0 without one. nav_msgs/Path is in the shared frame "map" and names no robot: its bytes are
listed under "both" and left out of the robots' totals. Bytes are the CDR as received (encapsulation header
included).
usage: scripts/mcap_bytes_per_robot.py FILE.mcap DURATION_S"""
import struct
import sys
from collections import defaultdict


def records(buf, pos, end):
    while pos + 9 <= end:
        op = buf[pos]
        (length,) = struct.unpack_from("<Q", buf, pos + 1)
        yield op, pos + 9, pos + 9 + length
        pos += 9 + length


def string(buf, pos):
    (n,) = struct.unpack_from("<I", buf, pos)
    return buf[pos + 4:pos + 4 + n].decode(), pos + 4 + n


def cdr_frame_id(data, offset=4):
    """The header frame id at `offset` (after sec, nanosec) and the position after it, CDR-aligned to 4."""
    (n,) = struct.unpack_from("<I", data, offset + 8)
    s = data[offset + 12:offset + 12 + n - 1].decode()
    end = offset + 12 + n
    return s, end + (-(end - 4) % 4)


def robot_of(topic, data):
    if topic.endswith("/keyframes") or topic.endswith("/corrected_poses"):
        _, at = cdr_frame_id(data)
        return struct.unpack_from("<I", data, at)[0]
    if topic.endswith("/path"):
        return None
    frame, _ = cdr_frame_id(data, 8 if topic.endswith("/tf") else 4)
    if frame.startswith("robot") and "/" in frame:
        return int(frame[5:frame.index("/")])
    return 0


def main():
    path, duration = sys.argv[1], float(sys.argv[2])
    buf = open(path, "rb").read()
    channels, total = {}, defaultdict(int)

    def visit(start, end):
        for op, a, b in records(buf, start, end):
            if op == 0x04:
                (cid,) = struct.unpack_from("<H", buf, a)
                channels[cid], _ = string(buf, a + 4)
            elif op == 0x05:
                (cid,) = struct.unpack_from("<H", buf, a)
                data = buf[a + 22:b]
                topic = channels[cid]
                total[(robot_of(topic, data), topic)] += len(data)
            elif op == 0x06:
                comp, at = string(buf, a + 28)
                if comp:
                    sys.exit("compressed chunks (%s): record without compression" % comp)
                (n,) = struct.unpack_from("<Q", buf, at)
                visit(at + 8, at + 8 + n)

    visit(8, len(buf))
    print("| robot | topic | bytes | kB/s |")
    print("|---|---|---|---|")
    for (robot, topic), n in sorted(total.items(), key=lambda k: (k[0][0] is None, k[0][0] or 0, k[0][1])):
        print("| %s | %s | %d | %.1f |" % ("both" if robot is None else robot, topic, n, n / duration / 1e3))
    robots = sorted({r for r, _ in total if r is not None})
    for r in robots:
        n = sum(v for (rr, _), v in total.items() if rr == r)
        print("| %d | all | %d | %.1f |" % (r, n, n / duration / 1e3))


if __name__ == "__main__":
    main()
