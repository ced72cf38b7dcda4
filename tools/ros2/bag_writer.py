#!/usr/bin/env python3
"""rosbag2 recordings of camera frames and ranges, written at test time by
libraries independent of the project, for tests/tests/bags.rs.

  bag_writer.py rosbag2 OUT --storage mcap|sqlite3 [--compression none|file|message] ...
      a rosbag2 bag directory written by `rosbags` (as `ros2 bag record`
      writes it; file compression gives `<name>.mcap.zstd` / `.db3.zstd`,
      message compression one zstd frame per message);
  bag_writer.py mcap OUT.mcap --chunk-compression zstd|lz4|none ...
      one MCAP file written by the `mcap` package's writer, chunks compressed.

Content is a function of the index, so the reader's output can be checked
byte for byte: frame i is a `bgr8` Image stamped BASE + i/fps with
frame_id `frame-i` and data byte j = (31*i + j) % 251; range k (topic
/rm_w/range_{k%4}, 20 Hz, 1 ms after its tick) reads 0.5 + k/1000 m.
Prints one JSON line: the counts, the time span and the bytes on disk.
"""

import argparse
import json
from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

BASE_NS = 1_700_000_000 * 1_000_000_000
CAMERA = "/rm_w/camera/image_color"
COMPRESSED = "/rm_w/camera/image_color/compressed"
RANGES = [f"/rm_w/range_{i}" for i in range(4)]
POSES = ["/optitrack/rm_w", "/optitrack/rm_c"]
# A type with sensor_msgs/msg/Range's exact fields under another name: its
# CDR decodes as a Range, so only the recorded type name tells them apart.
LOOKALIKE = "rm_msgs/msg/Range"
LOOKALIKE_DEF = """
std_msgs/Header header
uint8 radiation_type
float32 field_of_view
float32 min_range
float32 max_range
float32 range
"""


def typestore():
    ts = get_typestore(Stores.ROS2_HUMBLE)
    ts.register(get_types_from_msg(LOOKALIKE_DEF, LOOKALIKE))
    return ts


def stamp(ts, t_ns):
    return ts.types["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9)


def header(ts, t_ns, frame_id):
    return ts.types["std_msgs/msg/Header"](stamp=stamp(ts, t_ns), frame_id=frame_id)


def messages(ts, a):
    """(time_ns, topic, type, cdr bytes), in time order."""
    out = []
    n_pix = a.width * a.height * 3
    base = np.arange(n_pix, dtype=np.uint32)
    image = ts.types["sensor_msgs/msg/Image"]
    for i in range(a.frames):
        t = BASE_NS + i * 10**9 // a.fps
        if a.compressed_camera:
            msg = ts.types["sensor_msgs/msg/CompressedImage"](
                header=header(ts, t, f"frame-{i}"),
                format="jpeg",
                data=np.frombuffer(b"\xff\xd8\xff\xe0" + bytes([i % 256]) * 16, dtype=np.uint8),
            )
            out.append((t, CAMERA, "sensor_msgs/msg/CompressedImage", msg))
            continue
        data = ((base + 31 * i) % 251).astype(np.uint8)
        msg = image(
            header=header(ts, t, f"frame-{i}"),
            height=a.height,
            width=a.width,
            encoding="bgr8",
            is_bigendian=0,
            step=a.width * 3,
            data=data,
        )
        out.append((t, CAMERA, "sensor_msgs/msg/Image", msg))
    span = max(1, a.frames) * 10**9 // a.fps
    rng = ts.types["sensor_msgs/msg/Range"]
    k = 0
    while k * 50_000_000 < span and k < a.max_ranges:
        t = BASE_NS + k * 50_000_000 + 1_000_000
        topic = RANGES[k % 4]
        rtype = LOOKALIKE if (a.lookalike_range0 and k % 4 == 0) else "sensor_msgs/msg/Range"
        fields = dict(
            header=header(ts, t, f"tof_{k % 4}"),
            radiation_type=1,
            field_of_view=0.1,
            min_range=0.01,
            max_range=10.0,
            range=np.float32(0.5 + k / 1000),
        )
        msg = ts.types[rtype](**fields) if rtype == LOOKALIKE else rng(**fields)
        out.append((t, topic, rtype, msg))
        k += 1
    if a.poses:
        pose = ts.types["geometry_msgs/msg/PoseStamped"]
        p = ts.types["geometry_msgs/msg/Pose"]
        pt = ts.types["geometry_msgs/msg/Point"]
        q = ts.types["geometry_msgs/msg/Quaternion"]
        for j in range(span // 100_000_000):
            t = BASE_NS + j * 100_000_000 + 2_000_000
            for n, topic in enumerate(POSES):
                x = 0.0 if n == 0 else 5.0 - j * 0.05
                msg = pose(
                    header=header(ts, t, "world"),
                    pose=p(position=pt(x=x, y=0.0, z=0.0), orientation=q(x=0.0, y=0.0, z=0.0, w=1.0)),
                )
                out.append((t, topic, "geometry_msgs/msg/PoseStamped", msg))
    out.sort(key=lambda m: m[0])
    return [(t, topic, ty, ts.serialize_cdr(m, ty)) for t, topic, ty, m in out]


def write_rosbag2(a):
    from rosbags.rosbag2 import Writer
    from rosbags.rosbag2.enums import CompressionFormat, CompressionMode, StoragePlugin

    ts = typestore()
    msgs = messages(ts, a)
    storage = StoragePlugin.MCAP if a.storage == "mcap" else StoragePlugin.SQLITE3
    w = Writer(Path(a.out), version=8, storage_plugin=storage)
    if a.compression != "none":
        mode = CompressionMode.FILE if a.compression == "file" else CompressionMode.MESSAGE
        w.set_compression(mode, CompressionFormat.ZSTD)
    with w:
        conns = {}
        for _, topic, ty, _ in msgs:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, ty, typestore=ts)
        for t, topic, _, data in msgs:
            w.write(conns[topic], t, data)
    return msgs, sum(f.stat().st_size for f in Path(a.out).iterdir())


def write_mcap(a):
    from mcap.writer import CompressionType, Writer

    ts = typestore()
    msgs = messages(ts, a)
    comp = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
    with open(a.out, "wb") as f:
        w = Writer(f, compression=comp[a.chunk_compression], chunk_size=a.chunk_size)
        w.start(profile="ros2", library="mcap-python")
        schemas, channels = {}, {}
        for _, topic, ty, _ in msgs:
            if ty not in schemas:
                schemas[ty] = w.register_schema(ty, "ros2msg", ts.generate_msgdef(ty)[0].encode())
            if topic not in channels:
                channels[topic] = w.register_channel(topic, "cdr", schemas[ty])
        for seq, (t, topic, _, data) in enumerate(msgs):
            w.add_message(channels[topic], log_time=t, data=data, publish_time=t, sequence=seq)
        w.finish()
    return msgs, Path(a.out).stat().st_size


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("kind", choices=["rosbag2", "mcap"])
    ap.add_argument("out")
    ap.add_argument("--storage", choices=["mcap", "sqlite3"], default="mcap")
    ap.add_argument("--compression", choices=["none", "file", "message"], default="none")
    ap.add_argument("--chunk-compression", choices=["zstd", "lz4", "none"], default="zstd")
    ap.add_argument("--chunk-size", type=int, default=1 << 20)
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--width", type=int, default=64)
    ap.add_argument("--height", type=int, default=36)
    ap.add_argument("--fps", type=int, default=30)
    ap.add_argument("--max-ranges", type=int, default=10**9)
    ap.add_argument("--poses", action="store_true")
    ap.add_argument("--compressed-camera", action="store_true")
    ap.add_argument("--lookalike-range0", action="store_true")
    a = ap.parse_args()
    msgs, size = write_rosbag2(a) if a.kind == "rosbag2" else write_mcap(a)
    count = lambda pred: sum(1 for m in msgs if pred(m))
    print(json.dumps({
        "messages": len(msgs),
        "frames": count(lambda m: m[1] == CAMERA),
        "ranges": count(lambda m: m[1] in RANGES),
        "poses": count(lambda m: m[1] in POSES),
        "span_ns": msgs[-1][0] - msgs[0][0] if msgs else 0,
        "bytes": size,
    }))


if __name__ == "__main__":
    main()
