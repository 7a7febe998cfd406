#!/usr/bin/env python3
"""A synthetic long recording (default 24 hours; GNSS 20 Hz, IMU 100 Hz, CSV) for the large-input
measurements of `locomap features` (docs/performance.md).
Usage: scripts/long_recording.py OUT_DIR [HOURS] [IMU_HZ]"""
import math, os, random, sys

out = sys.argv[1]
hours = float(sys.argv[2]) if len(sys.argv) > 2 else 24.0
imu_hz = float(sys.argv[3]) if len(sys.argv) > 3 else 100.0
os.makedirs(out, exist_ok=True)
rng = random.Random(7)
t0, lat0, lon0 = 1690000000.0, 47.094, 14.5935
n_gnss = int(hours * 3600 * 20)
with open(os.path.join(out, "gnss.csv"), "w") as f:
    f.write("t,lat,lon,alt\n")
    heading, x, y = 0.3, 0.0, 0.0
    for i in range(n_gnss):
        heading += rng.gauss(0, 0.01)
        speed = 1.0 + 0.2 * math.sin(i / 400.0) + rng.gauss(0, 0.02)  # about 1 m/s
        x += 0.05 * speed * math.sin(heading)
        y += 0.05 * speed * math.cos(heading)
        # keep within about 1 km of the start
        if x * x + y * y > 1e6:
            heading += math.pi
        lat = lat0 + y / 111320.0
        lon = lon0 + x / (111320.0 * math.cos(math.radians(lat0)))
        f.write(f"{t0 + i * 0.05:.3f},{lat:.9f},{lon:.9f},{1150 + rng.gauss(0, 0.02):.3f}\n")
n_imu = int(hours * 3600 * imu_hz)
with open(os.path.join(out, "imu.csv"), "w") as f:
    f.write("t,gx,gy,gz,ax,ay,az\n")
    g = rng.gauss
    for i in range(n_imu):
        f.write(f"{t0 + i / imu_hz:.4f},{g(0, 0.05):.6f},{g(0, 0.05):.6f},{g(0, 0.05):.6f},"
                f"{g(0, 0.3):.5f},{g(0, 0.3):.5f},{9.81 + g(0, 0.3):.5f}\n")
