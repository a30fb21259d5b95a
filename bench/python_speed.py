#!/usr/bin/env python3
"""Whole-call figures of the Python module against the CLI (not a unit test: run by hand).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_speed.py [build-dir] [log]

1. plumb.calibrate from numpy arrays against the CLI's whole process (`plumb calibrate LOG
   -q`: start, read, calibrate, print) on the same log, best of 5 each: the module must be
   within 10 % of the CLI.
2. Calibration.apply on a log of 10 million samples (accelerometer and gyroscope): under 1 s.
"""

import os
import subprocess
import sys
import time

import numpy as np

import plumb

build = sys.argv[1] if len(sys.argv) > 1 else "build"
log_path = sys.argv[2] if len(sys.argv) > 2 else "examples/mems_protocol.csv"
cli = os.path.join(build, "plumb")


def best(f, runs=5, clock=time.perf_counter):
    times = []
    for _ in range(runs):
        t0 = clock()
        f()
        times.append(clock() - t0)
    return min(times)


def best_cpu(f, runs=5):
    """CPU time of this process (the calls are single-threaded): the wall time of an idle
    machine, whatever else shares its cores."""
    return best(f, runs, time.process_time)


# 1. calibrate: arrays in memory (parsed once with numpy, outside the timing) against the CLI.
data = np.loadtxt(log_path, delimiter=",", skiprows=1)
t, acc, gyro = data[:, 0].copy(), data[:, 1:4].copy(), data[:, 4:7].copy()
cli_s = best(lambda: subprocess.run([cli, "calibrate", log_path, "-q"], check=True,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
py_s = best(lambda: plumb.calibrate(plumb.Log(t=t, acc=acc, gyro=gyro)))
cli_cpu = best_cpu(lambda: subprocess.run([cli, "calibrate", log_path, "-q"], check=True,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
py_cpu = best_cpu(lambda: plumb.calibrate(plumb.Log(t=t, acc=acc, gyro=gyro)))
res = __import__("resource")
child = res.getrusage(res.RUSAGE_CHILDREN)
read_s = best(lambda: plumb.calibrate(plumb.read_log(log_path)))
print(f"calibrate {log_path} ({len(t)} samples): CLI process {cli_s * 1e3:.0f} ms, "
      f"plumb.calibrate(Log from arrays) {py_s * 1e3:.0f} ms ({py_s / cli_s:.2f} x the CLI), "
      f"plumb.calibrate(read_log) {read_s * 1e3:.0f} ms (wall times)")
# process_time() does not count children: the CLI's CPU time is its rusage over the runs.
cli_runs = 5 * 2  # the wall and the CPU loop above
print(f"  CPU: CLI {1e3 * (child.ru_utime + child.ru_stime) / cli_runs:.0f} ms per process "
      f"(mean), plumb.calibrate(Log) {py_cpu * 1e3:.0f} ms")

# 2. apply: 10 million samples of a raw-counts calibration.
cal = plumb.calibrate(plumb.read_log(log_path)).calibration
n = 10_000_000
rng = np.random.default_rng(1)
big = plumb.Log(t=np.arange(n) / 200.0, acc=rng.normal(0, 8000, (n, 3)),
                gyro=rng.normal(0, 100, (n, 3)))
apply_s = best(lambda: cal.apply(big), runs=3)
apply_cpu = best_cpu(lambda: cal.apply(big), runs=3)
out = cal.apply(big)
np.testing.assert_allclose(out.acc[:5], (big.acc[:5] - cal.accelerometer.bias)
                           @ cal.accelerometer.matrix.T, rtol=1e-12)
print(f"apply: {n} samples (acc + gyro) in {apply_s:.3f} s wall, {apply_cpu:.3f} s CPU "
      f"({n / apply_cpu / 1e6:.1f} M samples/s)")
