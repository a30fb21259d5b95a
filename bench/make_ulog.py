#!/usr/bin/env python3
"""A bench-profile PX4 ULog for bench/ulog_read.sh: sensor_accel:0 and sensor_gyro:0 at RATE Hz
for HOURS (the raw pair, as PX4's high-rate IMU logging profile writes it), plus
sensor_combined at a fifth of the rate and a 1 Hz vehicle_status-like topic, written from
the format specification (https://docs.px4.io/main/en/dev_log/ulog_file_format.html) with
white noise from a fixed seed. For timing only: tests compare plumb with @foxglove/ulog.

    make_ulog.py OUT.ulg [HOURS] [RATE]
"""
import random
import struct
import sys

out, hours, rate = sys.argv[1], float(sys.argv[2]) if len(sys.argv) > 2 else 0.25, \
    float(sys.argv[3]) if len(sys.argv) > 3 else 1000.0
rng = random.Random(1)


def msg(f, kind, body):
    f.write(struct.pack("<HB", len(body), ord(kind)) + body)


ACCEL = ("sensor_accel:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;"
         "float x;float y;float z;float temperature;uint32_t error_count;"
         "uint8_t[3] clip_counter;uint8_t samples;uint8_t[4] _padding0;")
GYRO = ("sensor_gyro:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;"
        "float x;float y;float z;float temperature;uint32_t error_count;uint8_t[3] clip_counter;"
        "uint8_t samples;uint8_t[4] _padding0;")
COMBINED = ("sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;"
            "int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;"
            "uint32_t accelerometer_integral_dt;uint8_t accelerometer_clipping;"
            "uint8_t[3] _padding0;")
STATUS = "vehicle_status:uint64_t timestamp;uint8_t arming_state;uint8_t[7] _padding0;"

with open(out, "wb") as f:
    f.write(b"ULog\x01\x12\x35\x01" + struct.pack("<Q", 0))
    msg(f, "B", bytes(40))
    key = b"char[3] sys_name"
    msg(f, "I", bytes([len(key)]) + key + b"PX4")
    for text in (ACCEL, GYRO, COMBINED, STATUS):
        msg(f, "F", text.encode())
    for mid, name in enumerate([b"sensor_accel", b"sensor_gyro", b"sensor_combined",
                                b"vehicle_status"]):
        msg(f, "A", struct.pack("<BH", 0, mid) + name)
    n = int(hours * 3600 * rate)
    step = 1e6 / rate
    for i in range(n):
        t = int(1_000_000 + i * step)
        a = (rng.gauss(0, 0.02), rng.gauss(0, 0.02), -9.81 + rng.gauss(0, 0.02))
        w = (rng.gauss(0, 0.001), rng.gauss(0, 0.001), rng.gauss(0, 0.001))
        msg(f, "D", struct.pack("<HQQI4fI3BB4x", 0, t + 50, t, 2424842, *a, 35.0, 0, 0, 0, 0, 1))
        msg(f, "D", struct.pack("<HQQI4fI3BB4x", 1, t + 60, t, 2424842, *w, 35.0, 0, 0, 0, 0, 1))
        if i % 5 == 0:
            msg(f, "D", struct.pack("<HQ3fIi3fIB3x", 2, t, *w, 5000, 0, *a, 5000, 0))
        if i % int(rate) == 0:
            msg(f, "D", struct.pack("<HQB7x", 3, t, 2))
