#!/usr/bin/env python3
"""ROS 2 test fixtures made by an independent implementation (the `rosbags`
package), for tests/tests/ros2.rs.

Commands:
  cdr OUTDIR            one CDR file per message type (both Range layouts),
                        serialised by rosbags, with the field values as JSON.
  decode FILE TYPE DISTRO
                        deserialise a CDR file with rosbags and print its
                        fields as JSON (for the project's encoder).
  hashes                print rosbags' RIHS01 type hashes as JSON.
  bag CSV OUT --storage mcap|sqlite3 --distro jazzy|humble [--frames N]
                        a rosbag2 recording of the recorded run: the four
                        ToF ranges (range_0..3 under /rm_w, the RSU's 10 Hz
                        deliveries; range_0 carries the table's RSU value,
                        the others are farther so that the minimum is it),
                        the tracker's poses of RM_w and RM_c (30 Hz
                        deliveries; RM_c on the x axis at the tracker's
                        distance), and optionally N small bgr8 frames.
  mcap-check FILE       read an MCAP file with the `mcap` package and print
                        its schemas and messages (JSON-decoded) as JSON.
"""
import argparse
import json
import sys
from pathlib import Path

from rosbags.typesys import Stores, get_typestore

TYPES = [
    "builtin_interfaces/msg/Time",
    "std_msgs/msg/Header",
    "sensor_msgs/msg/Range",
    "sensor_msgs/msg/Image",
    "sensor_msgs/msg/CompressedImage",
    "geometry_msgs/msg/PoseStamped",
    "std_msgs/msg/Bool",
    "std_msgs/msg/String",
]
BASE_S = 1_700_000_000  # the bag's clock: recording time + this epoch offset


def store(distro):
    return get_typestore(Stores.ROS2_HUMBLE if distro == "humble" else Stores.ROS2_JAZZY)


def samples(ts, distro):
    T = ts.types
    t = T["builtin_interfaces/msg/Time"](sec=12, nanosec=345678)
    h = T["std_msgs/msg/Header"](stamp=t, frame_id="rm_w/tof_1")
    rng = dict(header=h, radiation_type=1, field_of_view=0.5, min_range=0.1,
               max_range=10.0, range=1.25)
    if distro != "humble":
        rng["variance"] = 0.0025
    import numpy as np
    img = T["sensor_msgs/msg/Image"](header=h, height=2, width=3, encoding="bgr8",
                                      is_bigendian=0, step=9,
                                      data=np.arange(18, dtype=np.uint8))
    comp = T["sensor_msgs/msg/CompressedImage"](header=h, format="jpeg",
                                                data=np.array([0xFF, 0xD8, 1, 2, 3], dtype=np.uint8))
    P = T["geometry_msgs/msg/Point"](x=1.5, y=-2.25, z=0.125)
    Q = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.38268343, w=0.92387953)
    pose = T["geometry_msgs/msg/PoseStamped"](header=h, pose=T["geometry_msgs/msg/Pose"](position=P, orientation=Q))
    return {
        "builtin_interfaces/msg/Time": t,
        "std_msgs/msg/Header": h,
        "sensor_msgs/msg/Range": T["sensor_msgs/msg/Range"](**rng),
        "sensor_msgs/msg/Image": img,
        "sensor_msgs/msg/CompressedImage": comp,
        "geometry_msgs/msg/PoseStamped": pose,
        "std_msgs/msg/Bool": T["std_msgs/msg/Bool"](data=True),
        "std_msgs/msg/String": T["std_msgs/msg/String"](data="CROSS mode=normal danger=0.42"),
    }


def to_json(m):
    import numpy as np
    if isinstance(m, (int, float, str, bool)) or m is None:
        return m
    if isinstance(m, np.ndarray):
        return [int(x) for x in m]
    if isinstance(m, (np.floating,)):
        return float(m)
    if isinstance(m, (np.integer,)):
        return int(m)
    out = {}
    for k in m.__dataclass_fields__:
        if k.startswith("__") or k.isupper():  # __msgtype__ and constants are no fields
            continue
        out[k] = to_json(getattr(m, k))
    return out


def cmd_cdr(a):
    out = Path(a.outdir)
    out.mkdir(parents=True, exist_ok=True)
    for distro in ("jazzy", "humble"):
        ts = store(distro)
        for typ, msg in samples(ts, distro).items():
            name = f"{distro}__{typ.replace('/', '__')}"
            raw = bytes(ts.serialize_cdr(msg, typ))
            (out / f"{name}.cdr").write_bytes(raw)
            # The fields as rosbags reads them back (float32 fields rounded as on the wire).
            (out / f"{name}.json").write_text(json.dumps(to_json(ts.deserialize_cdr(raw, typ))))


def cmd_decode(a):
    ts = store(a.distro)
    msg = ts.deserialize_cdr(Path(a.file).read_bytes(), a.type)
    print(json.dumps(to_json(msg)))


def cmd_hashes(a):
    res = {}
    for distro in ("jazzy", "humble"):
        ts = store(distro)
        res[distro] = {t: ts.hash_rihs01(t) for t in TYPES}
    print(json.dumps(res))


def read_rows(csv_path):
    lines = Path(csv_path).read_text().splitlines()
    head = lines[0].split(",")
    rows = []
    for line in lines[1:]:
        cells = line.split(",")
        rows.append({(head[i] or "time"): c for i, c in enumerate(cells)})
    return rows


def deliveries(rows, stem):
    """Rows where `stem` delivered: flag set or value changed (as the
    project's replay_streams does)."""
    prev = None
    for r in rows:
        v = r[f"distance_{stem}"]
        if v == "":
            continue
        d = float(v)
        if r[f"{stem}_data"] == "True" or d != prev:
            yield float(r["time"]), d
        prev = d


def cmd_bag(a):
    from rosbags.rosbag2 import StoragePlugin, Writer
    import numpy as np
    ts = store(a.distro)
    T = ts.types
    rows = read_rows(a.csv)
    plugin = StoragePlugin.MCAP if a.storage == "mcap" else StoragePlugin.SQLITE3
    out = Path(a.out)
    if out.exists():
        import shutil
        shutil.rmtree(out)
    ns = a.namespace
    msgs = []

    def stamp(t):
        ns_ = BASE_S * 1_000_000_000 + int(round(t * 1e9))
        return ns_, T["builtin_interfaces/msg/Time"](sec=ns_ // 1_000_000_000, nanosec=ns_ % 1_000_000_000)

    offsets = [0.0, 0.05, 0.12, 0.3]
    for t, d in deliveries(rows, "range"):
        tns, st = stamp(t)
        for i, off in enumerate(offsets):
            f = dict(header=T["std_msgs/msg/Header"](stamp=st, frame_id=f"{ns}/tof_{i}"),
                     radiation_type=1, field_of_view=0.35, min_range=0.05, max_range=10.0,
                     range=float(np.float32(d + off)))
            if a.distro != "humble":
                f["variance"] = 0.0
            # The four sensors answer a few ms apart, as on the robot.
            msgs.append((tns + i * 2_000_000, f"/{ns}/range_{i}", "sensor_msgs/msg/Range", T["sensor_msgs/msg/Range"](**f)))
    for t, d in deliveries(rows, "tracker"):
        tns, st = stamp(t)
        for name, x in (("rm_w", 0.0), ("rm_c", d)):
            P = T["geometry_msgs/msg/Point"](x=x, y=0.0, z=0.0)
            Q = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
            msgs.append((tns, f"/optitrack/{name}", "geometry_msgs/msg/PoseStamped",
                         T["geometry_msgs/msg/PoseStamped"](header=T["std_msgs/msg/Header"](stamp=st, frame_id="world"),
                                                            pose=T["geometry_msgs/msg/Pose"](position=P, orientation=Q))))
    t0 = float(rows[0]["time"])
    for k in range(a.frames):
        tns, st = stamp(t0 + 0.1 * k)
        w, h = 64, 48
        data = np.zeros((h, w, 3), dtype=np.uint8)
        data[:, :, 0] = np.arange(w, dtype=np.uint8)[None, :] * 3
        data[:, :, 2] = 200
        msgs.append((tns, f"/{ns}/camera/image_color", "sensor_msgs/msg/Image",
                     T["sensor_msgs/msg/Image"](header=T["std_msgs/msg/Header"](stamp=st, frame_id="camera"),
                                                height=h, width=w, encoding="bgr8", is_bigendian=0,
                                                step=w * 3, data=data.reshape(-1))))
    msgs.sort(key=lambda m: m[0])
    with Writer(out, version=9, storage_plugin=plugin) as w:
        conns = {}
        for tns, topic, typ, msg in msgs:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, typ, typestore=ts)
            w.write(conns[topic], tns, bytes(ts.serialize_cdr(msg, typ)))
    print(json.dumps({"messages": len(msgs), "first_ns": msgs[0][0], "last_ns": msgs[-1][0]}))


def cmd_mcap_check(a):
    from mcap.reader import make_reader
    with open(a.file, "rb") as f:
        r = make_reader(f)
        schemas = {}
        messages = []
        for schema, channel, message in r.iter_messages():
            schemas[schema.name] = {"encoding": schema.encoding, "data": json.loads(schema.data)}
            messages.append({"topic": channel.topic, "encoding": channel.message_encoding,
                             "log_time": message.log_time, "data": json.loads(message.data)})
    print(json.dumps({"schemas": schemas, "messages": messages}))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("cdr"); s.add_argument("outdir"); s.set_defaults(f=cmd_cdr)
    s = sub.add_parser("decode"); s.add_argument("file"); s.add_argument("type"); s.add_argument("distro"); s.set_defaults(f=cmd_decode)
    s = sub.add_parser("hashes"); s.set_defaults(f=cmd_hashes)
    s = sub.add_parser("bag"); s.add_argument("csv"); s.add_argument("out")
    s.add_argument("--storage", choices=["mcap", "sqlite3"], default="mcap")
    s.add_argument("--distro", choices=["jazzy", "humble"], default="jazzy")
    s.add_argument("--namespace", default="rm_w")
    s.add_argument("--frames", type=int, default=0)
    s.set_defaults(f=cmd_bag)
    s = sub.add_parser("mcap-check"); s.add_argument("file"); s.set_defaults(f=cmd_mcap_check)
    a = p.parse_args()
    a.f(a)


if __name__ == "__main__":
    sys.exit(main())
