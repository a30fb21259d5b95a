#!/usr/bin/python3
"""ROS 1 bag fixtures for plumb's tests, written by Debian's python3-rosbag.

    /usr/bin/python3 make_ros1_fixtures.py OUT_DIR examples/mems_protocol.csv

The CSV's rows become sensor_msgs/Imu messages on /imu/data_raw (raw counts as they are),
stamped 1700000000 s + t exactly, in bags with uncompressed, bz2 and lz4 chunks; then a copy
of the bz2 bag with one chunk in its middle overwritten (damaged), and a bag whose chunks
are written out of time order (rosbag sorts them by the index when it reads).
"""
import sys

import rosbag
import rospy
from sensor_msgs.msg import Imu

out, csv = sys.argv[1], sys.argv[2]
T0 = 1700000000


def samples():
    with open(csv) as f:
        next(f)
        for line in f:
            if not line.strip():
                continue
            fields = line.strip().split(",")
            whole, _, frac = fields[0].partition(".")
            ns = int(whole) * 1000000000 + int((frac + "000000000")[:9])
            yield ns, [float(v) for v in fields[1:7]]


def imu(seq, ns, v):
    m = Imu()
    m.header.seq = seq
    m.header.stamp = rospy.Time(T0 + ns // 1000000000, ns % 1000000000)
    m.header.frame_id = "imu_link"
    m.orientation.w = 1.0
    m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = v[0:3]
    m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = v[3:6]
    return m


rows = list(samples())
for comp in ("none", "bz2", "lz4"):
    with rosbag.Bag(f"{out}/example_{comp}.bag", "w", compression=comp,
                    chunk_threshold=256 * 1024) as bag:
        for i, (ns, v) in enumerate(rows):
            m = imu(i, ns, v)
            bag.write("/imu/data_raw", m, m.header.stamp + rospy.Duration(0, 1000000))

# Chunks out of time order: the second half of the samples first (each half its own chunks).
with rosbag.Bag(f"{out}/unsorted.bag", "w", compression="bz2", chunk_threshold=256 * 1024) as bag:
    half = len(rows) // 2
    for part in (rows[half:], rows[:half]):
        for ns, v in part:
            m = imu(0, ns, v)
            bag.write("/imu/data_raw", m, m.header.stamp + rospy.Duration(0, 1000000))
        bag.flush()

# A damaged chunk: bytes in the middle of the bz2 bag overwritten.
data = bytearray(open(f"{out}/example_bz2.bag", "rb").read())
middle = len(data) // 2
data[middle:middle + 64] = b"\xff" * 64
open(f"{out}/corrupt_chunk.bag", "wb").write(bytes(data))
print(f"make_ros1_fixtures.py: wrote the ROS 1 fixtures in {out}")
