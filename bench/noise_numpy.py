#!/usr/bin/env python3
"""The numpy peer of `plumb noise` (bench/noise_3h.sh times it beside plumb; not a test).

    python3 bench/noise_numpy.py /tmp/plumb-noise-bench/still_3h.csv

Reads the CSV with numpy.loadtxt, then the overlapping Allan deviation of the six sensor
columns at the grid plumb uses (10 points a decade, m up to a tenth of the log) from
cumulative sums, vectorised over the offsets; prints the time of each part and the total.
"""

import sys
import time

import numpy as np

path = sys.argv[1] if len(sys.argv) > 1 else "/tmp/plumb-noise-bench/still_3h.csv"
t0 = time.perf_counter()
data = np.loadtxt(path, delimiter=",", skiprows=1)
t1 = time.perf_counter()
y = data[:, 1:7] - data[0, 1:7]
rate = (len(data) - 1) / (data[-1, 0] - data[0, 0])
sums = np.vstack([np.zeros((1, 6)), np.cumsum(y, axis=0)])
n = len(y)
ms = np.unique(np.round(10 ** (np.arange(0, np.log10(n // 10) * 10 + 1) / 10)).astype(int))
adev = []
for m in ms[ms <= n // 10]:
    d = sums[2 * m :] - 2 * sums[m:-m] + sums[: -2 * m]
    adev.append(np.sqrt((d * d).sum(axis=0) / (2.0 * m * m * len(d))))
t2 = time.perf_counter()
print(f"numpy: {n} rows, {rate:.6g} Hz: read {t1 - t0:.2f} s, Allan deviation ({len(adev)} "
      f"cluster sizes x 6 columns) {t2 - t1:.2f} s, total {t2 - t0:.2f} s")
print("white noise (adev at tau = 1 s):",
      " ".join(f"{a:.4g}" for a in adev[int(np.searchsorted(ms, round(rate)))]))
