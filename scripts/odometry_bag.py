#!/usr/bin/env python3
"""Writes tests/fixtures/bags/husky_odom.bag with the Python `rosbags` package, independently of
locomap's readers: a ground robot's log as a Clearpath Husky publishes it, wheel odometry on
/husky_velocity_controller/odom (nav_msgs/Odometry, 20 Hz) beside /navsat/fix
(sensor_msgs/NavSatFix, 20 Hz) and /imu/data (sensor_msgs/Imu, 100 Hz, no orientation), and no
GNSS velocity. Plus husky_odom_speed.csv: t and the wheel speed a reader must produce,
sqrt(vx^2 + vy^2) of the odometry's twist (child frame base_link), bit for bit.

The drive: the first 2 s of recordings/sample (fixes and IMU rows as they are). The wheels
overstate the GNSS speed by 12 % (slip) plus a sideways 0.03 m/s; the odometry's pose is
integrated from it and never read.

Run: python3 -m venv /tmp/pyenv && /tmp/pyenv/bin/pip install rosbags numpy
     /tmp/pyenv/bin/python scripts/odometry_bag.py
"""

import math
from pathlib import Path

import numpy as np
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_typestore

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "tests" / "fixtures" / "bags"
SECONDS = 2.0
SLIP = 1.12
SIDEWAYS = 0.03


def stamp_of(text):
    whole, _, frac = text.partition(".")
    return int(whole), int((frac + "000000000")[:9])


def seconds(sec, nsec):
    return float(sec) + float(nsec) * 1e-9


def read_csv(path):
    lines = path.read_text().splitlines()
    head = lines[0].split(",")
    return [dict(zip(head, line.split(","))) for line in lines[1:]]


def main():
    store = get_typestore(Stores.ROS1_NOETIC)
    T = store.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    Vector3, Quaternion = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]

    def header(sec, nsec, frame):
        return Header(seq=0, stamp=Time(sec=sec, nanosec=nsec), frame_id=frame)

    gnss = read_csv(ROOT / "recordings" / "sample" / "gnss.csv")
    imu = read_csv(ROOT / "recordings" / "sample" / "imu.csv")
    t0 = float(gnss[0]["t"])
    out, speeds = [], []
    prev = None
    x = y = 0.0
    for r in gnss:
        if float(r["t"]) - t0 >= SECONDS:
            break
        sec, nsec = stamp_of(r["t"])
        lat, lon, alt = float(r["lat"]), float(r["lon"]), float(r["alt"])
        fix = T["sensor_msgs/msg/NavSatFix"](
            header=header(sec, nsec, "navsat_link"),
            status=T["sensor_msgs/msg/NavSatStatus"](status=0, service=1),
            latitude=lat,
            longitude=lon,
            altitude=alt,
            position_covariance=np.zeros(9),
            position_covariance_type=0,
        )
        ns = sec * 10**9 + nsec
        out.append(("/navsat/fix", "sensor_msgs/msg/NavSatFix", ns, fix))
        if prev is None:
            v = 0.0
        else:
            dt = seconds(sec, nsec) - seconds(*prev[:2])
            k = 6371000.0 * math.pi / 180.0
            ve = (lon - prev[3]) * k * math.cos(math.radians(lat)) / dt
            vn = (lat - prev[2]) * k / dt
            v = math.sqrt(ve * ve + vn * vn)
        prev = (sec, nsec, lat, lon)
        vx, vy = SLIP * v, SIDEWAYS
        x += vx * 0.05
        twist = T["geometry_msgs/msg/Twist"](
            linear=Vector3(x=vx, y=vy, z=0.0), angular=Vector3(x=0.0, y=0.0, z=0.02)
        )
        pose = T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
            orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0),
        )
        odom = T["nav_msgs/msg/Odometry"](
            header=header(sec, nsec, "odom"),
            child_frame_id="base_link",
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](
                twist=twist, covariance=np.full(36, 0.001)
            ),
        )
        out.append(("/husky_velocity_controller/odom", "nav_msgs/msg/Odometry", ns + 1, odom))
        speeds.append((seconds(sec, nsec), math.sqrt(vx * vx + vy * vy)))
    for r in imu:
        if float(r["t"]) - t0 >= SECONDS:
            break
        sec, nsec = stamp_of(r["t"])
        m = T["sensor_msgs/msg/Imu"](
            header=header(sec, nsec, "imu_link"),
            orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0),
            orientation_covariance=np.array([-1.0] + [0.0] * 8),
            angular_velocity=Vector3(x=float(r["gx"]), y=float(r["gy"]), z=float(r["gz"])),
            angular_velocity_covariance=np.zeros(9),
            linear_acceleration=Vector3(x=float(r["ax"]), y=float(r["ay"]), z=float(r["az"])),
            linear_acceleration_covariance=np.zeros(9),
        )
        out.append(("/imu/data", "sensor_msgs/msg/Imu", sec * 10**9 + nsec + 2, m))
    out.sort(key=lambda e: e[2])
    path = OUT / "husky_odom.bag"
    path.unlink(missing_ok=True)
    with Writer(path) as w:
        conns = {}
        for topic, ty, ns, msg in out:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, ty, typestore=store)
            w.write(conns[topic], ns, store.serialize_ros1(msg, ty))
    lines = ["t,wheel_speed_mps"] + [f"{t!r},{s!r}" for t, s in speeds]
    (OUT / "husky_odom_speed.csv").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
