#!/usr/bin/env python3
"""Writes the ROS bag fixtures in tests/fixtures/bags/ with the Python `rosbags` package (and
foxglove's `mcap` writer for the lz4-chunked MCAP, which rosbags does not write), independently of
locomap's readers, plus the CSV pair every bag must read back to bit for bit.

The drive: the first 15 s of recordings/sample (GNSS 20 Hz, IMU 100 Hz) with an orientation
(roll integrated from the roll rate, a small pitch and yaw) and a receiver velocity, published as
sensor_msgs/NavSatFix on /fix, sensor_msgs/Imu on /imu/data and
geometry_msgs/TwistWithCovarianceStamped on /fix_velocity. Three extra fixes are not fixes (two
with status -1, one with a NaN latitude): every reader must drop and count them. The velocity
topic is received 0.8 s late (bag time = stamp + 0.8 s): readers use the header stamps and warn.

Two lengths, so the fixtures stay small: the whole 15 s only as `drive_mcap_zstd/` (a ROS 2
bag, zstd chunks; what `features`, `ingest` and the README's steps need), and the first 0.5 s
(10 fixes, 50 IMU messages) in every other storage and compression (`drive.bag` ...), each with
its CSV pair (`drive_gnss.csv`/`drive_imu.csv`, `drive_short_gnss.csv`/`drive_short_imu.csv`).

The CSV pair holds what a reader must produce: time `sec + nsec * 1e-9` (the reader's rule, the
same IEEE operations here), roll `atan2(2(w x + y z), 1 - 2(x^2 + y^2))`, speed `sqrt(vx^2 + vy^2)`,
every float written with repr (round trip).

Run: python3 -m venv /tmp/pyenv && /tmp/pyenv/bin/pip install rosbags mcap lz4 numpy
     /tmp/pyenv/bin/python scripts/ros_bags.py
"""

import math
import shutil
from pathlib import Path

from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.typesys import Stores, get_typestore

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "tests" / "fixtures" / "bags"
SECONDS = 15.0
SHORT_SECONDS = 0.5
VELOCITY_LAG_NS = 800_000_000
RECEIVE_LAG_NS = 2_000_000


def stamp_of(text):
    """(sec, nsec) of a decimal time string, exactly."""
    whole, _, frac = text.partition(".")
    return int(whole), int((frac + "000000000")[:9])


def seconds(sec, nsec):
    return float(sec) + float(nsec) * 1e-9


def read_csv(path):
    lines = path.read_text().splitlines()
    head = lines[0].split(",")
    return [dict(zip(head, line.split(","))) for line in lines[1:]]


def drive(duration):
    gnss_rows = read_csv(ROOT / "recordings" / "sample" / "gnss.csv")
    imu_rows = read_csv(ROOT / "recordings" / "sample" / "imu.csv")
    t0 = float(gnss_rows[0]["t"])
    fixes, imus, vels = [], [], []
    prev = None
    for r in gnss_rows:
        if float(r["t"]) - t0 >= duration:
            break
        sec, nsec = stamp_of(r["t"])
        lat, lon, alt = float(r["lat"]), float(r["lon"]), float(r["alt"])
        fixes.append(dict(sec=sec, nsec=nsec, status=0, lat=lat, lon=lon, alt=alt))
        # A receiver velocity: east/north metres per second from the position change.
        if prev is None:
            vx, vy = 0.0, 0.0
        else:
            dt = seconds(sec, nsec) - seconds(prev["sec"], prev["nsec"])
            k = 6371000.0 * math.pi / 180.0
            vx = (lon - prev["lon"]) * k * math.cos(math.radians(lat)) / dt
            vy = (lat - prev["lat"]) * k / dt
        vels.append(dict(sec=sec, nsec=nsec, vx=vx, vy=vy, vz=0.01))
        prev = fixes[-1]
    roll = 0.0
    prev_t = None
    for r in imu_rows:
        t = float(r["t"])
        if t - t0 >= duration:
            break
        sec, nsec = stamp_of(r["t"])
        g = [float(r[c]) for c in ("gx", "gy", "gz")]
        a = [float(r[c]) for c in ("ax", "ay", "az")]
        if prev_t is not None:
            roll += g[0] * (t - prev_t)
        prev_t = t
        pitch, yaw = 0.02, 0.3 + 0.01 * (t - t0)
        cr, sr = math.cos(roll / 2), math.sin(roll / 2)
        cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
        cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
        q = (
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        )
        imus.append(dict(sec=sec, nsec=nsec, g=g, a=a, q=q))
    return fixes, imus, vels


def with_non_fixes(fixes):
    """The fixes plus three that are not (inserted 25 ms after fixes 2, 5 and 8)."""
    out = []
    for i, f in enumerate(fixes):
        out.append(f)
        if i in (2, 5, 8):
            bad = dict(f, nsec=f["nsec"] + 25_000_000)
            if i == 5:
                bad["lat"] = float("nan")
            else:
                bad["status"] = -1
            out.append(bad)
    return out


def messages(store, ros1, duration):
    """(topic, msgtype, bag time ns, message) in bag order, and the message classes."""
    T = store.types
    ty = lambda name: T[name]  # noqa: E731

    def header(sec, nsec, frame):
        Time = ty("builtin_interfaces/msg/Time")
        Header = ty("std_msgs/msg/Header")
        if ros1:
            return Header(seq=0, stamp=Time(sec=sec, nanosec=nsec), frame_id=frame)
        return Header(stamp=Time(sec=sec, nanosec=nsec), frame_id=frame)

    import numpy as np

    fixes, imus, vels = drive(duration)
    Vector3 = ty("geometry_msgs/msg/Vector3")
    out = []
    for f in with_non_fixes(fixes):
        status = ty("sensor_msgs/msg/NavSatStatus")(status=f["status"], service=1)
        m = ty("sensor_msgs/msg/NavSatFix")(
            header=header(f["sec"], f["nsec"], "gps"),
            status=status,
            latitude=f["lat"],
            longitude=f["lon"],
            altitude=f["alt"],
            position_covariance=np.zeros(9),
            position_covariance_type=2,
        )
        t = f["sec"] * 10**9 + f["nsec"] + RECEIVE_LAG_NS
        out.append(("/fix", "sensor_msgs/msg/NavSatFix", t, m))

    for i in imus:
        x, y, z, w = i["q"]
        m = ty("sensor_msgs/msg/Imu")(
            header=header(i["sec"], i["nsec"], "imu_link"),
            orientation=ty("geometry_msgs/msg/Quaternion")(x=x, y=y, z=z, w=w),
            orientation_covariance=np.array([0.01] + [0.0] * 8),
            angular_velocity=Vector3(x=i["g"][0], y=i["g"][1], z=i["g"][2]),
            angular_velocity_covariance=np.zeros(9),
            linear_acceleration=Vector3(x=i["a"][0], y=i["a"][1], z=i["a"][2]),
            linear_acceleration_covariance=np.zeros(9),
        )
        t = i["sec"] * 10**9 + i["nsec"] + RECEIVE_LAG_NS
        out.append(("/imu/data", "sensor_msgs/msg/Imu", t, m))
    for v in vels:
        twist = ty("geometry_msgs/msg/Twist")(
            linear=Vector3(x=v["vx"], y=v["vy"], z=v["vz"]),
            angular=Vector3(x=0.0, y=0.0, z=0.0),
        )
        m = ty("geometry_msgs/msg/TwistWithCovarianceStamped")(
            header=header(v["sec"], v["nsec"], "gps"),
            twist=ty("geometry_msgs/msg/TwistWithCovariance")(
                twist=twist, covariance=np.zeros(36)
            ),
        )
        t = v["sec"] * 10**9 + v["nsec"] + VELOCITY_LAG_NS
        out.append(("/fix_velocity", "geometry_msgs/msg/TwistWithCovarianceStamped", t, m))
    out.sort(key=lambda e: e[2])
    return out, fixes, imus, vels


def write_csv(stem, fixes, imus, vels):
    """The pair a reader must reproduce bit for bit (`<stem>_gnss.csv`, `<stem>_imu.csv`)."""
    lines = ["t,lat,lon,alt,speed_mps"]
    for f, v in zip(fixes, vels):
        speed = math.sqrt(v["vx"] * v["vx"] + v["vy"] * v["vy"])
        t = seconds(f["sec"], f["nsec"])
        lines.append(f"{t!r},{f['lat']!r},{f['lon']!r},{f['alt']!r},{speed!r}")
    (OUT / f"{stem}_gnss.csv").write_text("\n".join(lines) + "\n")
    lines = ["t,gx,gy,gz,ax,ay,az,roll"]
    for i in imus:
        x, y, z, w = i["q"]
        roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
        vals = [seconds(i["sec"], i["nsec"])] + i["g"] + i["a"] + [roll]
        lines.append(",".join(repr(v) for v in vals))
    (OUT / f"{stem}_imu.csv").write_text("\n".join(lines) + "\n")


def write_ros1(name, compression, duration):
    store = get_typestore(Stores.ROS1_NOETIC)
    msgs, *_ = messages(store, ros1=True, duration=duration)
    path = OUT / name
    path.unlink(missing_ok=True)
    w = Writer1(path)
    if compression is not None:
        w.set_compression(compression)
    w.chunk_threshold = 8 * 1024
    with w:
        conns = {}
        for topic, msgtype, t, m in msgs:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=store)
            w.write(conns[topic], t, store.serialize_ros1(m, msgtype))


def write_ros2(name, plugin, mode, duration):
    store = get_typestore(Stores.ROS2_HUMBLE)
    msgs, *_ = messages(store, ros1=False, duration=duration)
    path = OUT / name
    if path.exists():
        shutil.rmtree(path)
    w = Writer2(path, version=9, storage_plugin=plugin)
    if mode is not None:
        w.set_compression(mode, CompressionFormat.ZSTD)
    with w:
        conns = {}
        for topic, msgtype, t, m in msgs:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=store)
            w.write(conns[topic], t, store.serialize_cdr(m, msgtype))


def write_mcap_lz4(name, duration):
    """A bare .mcap file (no folder, no metadata.yaml) with lz4 chunks of 4 KiB."""
    store = get_typestore(Stores.ROS2_HUMBLE)
    msgs, *_ = messages(store, ros1=False, duration=duration)
    path = OUT / name
    with open(path, "wb") as f:
        w = McapWriter(f, chunk_size=4 * 1024, compression=CompressionType.LZ4)
        w.start(profile="ros2", library="locomap fixtures (mcap python)")
        channels = {}
        for topic, msgtype, t, m in msgs:
            if topic not in channels:
                msgdef, _ = store.generate_msgdef(msgtype, ros_version=2)
                schema = w.register_schema(msgtype, "ros2msg", msgdef.encode())
                channels[topic] = w.register_channel(topic, "cdr", schema)
            w.add_message(channels[topic], log_time=t, data=bytes(store.serialize_cdr(m, msgtype)), publish_time=t)
        w.finish()


def write_misc(name):
    """A small MCAP (uncompressed, bare file) for the edge cases: the first second, an IMU without
    orientation (orientation_covariance[0] = -1), a second NavSatFix topic without messages, and
    the velocity as a geometry_msgs/TwistStamped on /vel (0.8 s late, as in the drive)."""
    store = get_typestore(Stores.ROS2_HUMBLE)
    msgs, *_ = messages(store, ros1=False, duration=SECONDS)
    path = OUT / name
    with open(path, "wb") as f:
        w = McapWriter(f, compression=CompressionType.NONE)
        w.start(profile="ros2", library="locomap fixtures (mcap python)")
        channels = {}

        def channel(topic, msgtype):
            if topic not in channels:
                msgdef, _ = store.generate_msgdef(msgtype, ros_version=2)
                schema = w.register_schema(msgtype, "ros2msg", msgdef.encode())
                channels[topic] = w.register_channel(topic, "cdr", schema)
            return channels[topic]

        channel("/empty_fix", "sensor_msgs/msg/NavSatFix")
        TwistStamped = store.types["geometry_msgs/msg/TwistStamped"]
        stamp_ns = lambda m: m.header.stamp.sec * 10**9 + m.header.stamp.nanosec  # noqa: E731
        first = stamp_ns(msgs[0][3])
        for topic, msgtype, t, m in msgs:
            if stamp_ns(m) > first + 10**9:
                continue
            if topic == "/fix_velocity":
                # As nmea_navsat_driver publishes it: a TwistStamped on /vel, no covariance.
                topic, msgtype = "/vel", "geometry_msgs/msg/TwistStamped"
                m = TwistStamped(header=m.header, twist=m.twist.twist)
            if topic == "/imu/data":
                m.orientation_covariance[0] = -1.0
            w.add_message(channel(topic, msgtype), log_time=t, data=bytes(store.serialize_cdr(m, msgtype)), publish_time=t)
        w.finish()


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    store = get_typestore(Stores.ROS2_HUMBLE)
    for stem, duration in (("drive", SECONDS), ("drive_short", SHORT_SECONDS)):
        _, fixes, imus, vels = messages(store, ros1=False, duration=duration)
        write_csv(stem, fixes, imus, vels)
    short = SHORT_SECONDS
    write_ros1("drive.bag", None, short)
    write_ros1("drive_bz2.bag", Writer1.CompressionFormat.BZ2, short)
    write_ros1("drive_lz4.bag", Writer1.CompressionFormat.LZ4, short)
    write_ros2("drive_db3", StoragePlugin.SQLITE3, None, short)
    write_ros2("drive_mcap", StoragePlugin.MCAP, None, short)
    # The whole drive, once, compressed: what features, ingest and the README's steps read.
    write_ros2("drive_mcap_zstd", StoragePlugin.MCAP, CompressionMode.STORAGE, SECONDS)
    # rosbag2's own compression (not the storage's): every message, or the whole file, zstd.
    write_ros2("drive_db3_message_zstd", StoragePlugin.SQLITE3, CompressionMode.MESSAGE, short)
    write_ros2("drive_mcap_file_zstd", StoragePlugin.MCAP, CompressionMode.FILE, short)
    write_mcap_lz4("drive_lz4.mcap", short)
    write_misc("edge_cases.mcap")
    for p in sorted(OUT.rglob("*")):
        if p.is_file():
            print(f"{p.relative_to(ROOT)}: {p.stat().st_size} bytes")


if __name__ == "__main__":
    main()
