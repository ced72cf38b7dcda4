#!/usr/bin/env python3
"""A stand-in for a RoboMaster robot on rmw_zenoh, written independently of
the project's Rust code (eclipse-zenoh for Zenoh, rosbags for CDR), for
tests/tests/ros2.rs.

It listens as a Zenoh peer (the bridge reaches it in client mode, as it
would reach rmw_zenohd), declares a node and its publishers as liveliness
tokens in rmw_zenoh's format (docs/design.md), and publishes the four ToF
ranges of /<ns>/range_0..3 at 10 Hz (a car approaching at 0.5 m/s from
4 m) with the 33-byte attachment, and the tracker's poses at 30 Hz. It
plays either distribution (`--distro`): Humble writes `TypeHashNotSupported`
where Jazzy writes the RIHS01 hash, in keys and tokens, and its Range has no
`variance`. `--tof` names the enabled sensors (robomaster_ros publishes only
those). `--camera` adds robomaster_ros's on-demand camera: bgr8 640x360
frames on `camera/image_color`, published only while some other session
declares a subscription token for that topic (the driver's
`camera.video.raw` = 2, ON_DEMAND, counts subscribers the same way).
`--drone-distro` adds a second robot in the same process, the drone
(`--drone-namespace`, on its own distribution): its node, and its on-demand
`camera/image_color`, keyed with the drone's own type-hash field, which
streams while some other session declares a subscription token for that
topic and type, whatever the token's hash field (rmw_zenoh's
`GraphCache::count_subscriptions` and its matched events go by topic name
and type: `rmw_zenoh_cpp/src/detail/graph_cache.cpp`,
`update_topic_map_for_put`, rolling). It
also sends one sample with malformed CDR, one with a wrong type hash and
one without attachment. Meanwhile it subscribes, as a plain Zenoh
subscriber, to the bridge's decision topics and checks every sample's key,
attachment and CDR bytes, and reads the bridge's liveliness tokens. It
prints one JSON summary line at the end.
"""
import argparse
import json
import struct
import sys
import threading
import time

import zenoh
from rosbags.typesys import Stores, get_typestore

ts = get_typestore(Stores.ROS2_JAZZY)
T = ts.types
H = {t: ts.hash_rihs01(t) for t in ("sensor_msgs/msg/Range", "geometry_msgs/msg/PoseStamped",
                                    "std_msgs/msg/Bool", "std_msgs/msg/String", "sensor_msgs/msg/Image")}
HUMBLE_HASH = "TypeHashNotSupported"


def dds(t):
    pkg, kind, name = t.split("/")
    return f"{pkg}::{kind}::dds_::{name}_"


def key(domain, topic, t, h=None):
    return f"{domain}/{topic.strip('/')}/{dds(t)}/{h or H[t]}"


def camera_frame(tns, seq):
    """A 640x360 bgr8 frame (robomaster_ros's default resolution)."""
    w, h = 640, 360
    row = bytes((x * 255 // w) for x in range(w)) * 3
    data = row[: w * 3] * h
    return T["sensor_msgs/msg/Image"](header=T["std_msgs/msg/Header"](stamp=stamp(tns), frame_id="camera_optical_link"),
                                      height=h, width=w, encoding="bgr8", is_bigendian=0, step=w * 3,
                                      data=__import__("numpy").frombuffer(data, dtype="uint8"))


def stamp(ns):
    return T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--listen", required=True)
    p.add_argument("--namespace", default="rm_w")
    p.add_argument("--domain", type=int, default=0)
    p.add_argument("--seconds", type=float, default=6.0)
    p.add_argument("--wait-bridge", type=float, default=15.0)
    p.add_argument("--distro", choices=["humble", "jazzy"], default="jazzy")
    p.add_argument("--tof", default="0,1,2,3", help="the enabled ToF sensors")
    p.add_argument("--camera", action="store_true", help="an on-demand camera/image_color")
    p.add_argument("--drone-distro", choices=["humble", "jazzy"], help="add the drone robot on this distribution")
    p.add_argument("--drone-namespace", default="rm_d")
    a = p.parse_args()
    ns = a.namespace
    humble = a.distro == "humble"
    tofs = [int(x) for x in a.tof.split(",") if x]
    hts = get_typestore(Stores.ROS2_HUMBLE) if humble else ts

    def hf(t):
        return HUMBLE_HASH if humble else H[t]

    def rkey(topic, t):
        return key(a.domain, topic, t, hf(t))
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("listen/endpoints", json.dumps([a.listen]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    s = zenoh.open(conf)
    zid = str(s.zid())
    tokens = [s.liveliness().declare_token(f"@ros2_lv/{a.domain}/{zid}/0/0/NN/%/%{ns}/robomaster")]
    gids = {}
    pubs = {}
    eid = 10
    topics = [(f"/{ns}/range_{i}", "sensor_msgs/msg/Range") for i in tofs]
    topics += [("/optitrack/rm_w", "geometry_msgs/msg/PoseStamped"), ("/optitrack/rm_c", "geometry_msgs/msg/PoseStamped")]
    cam_topic = f"/{ns}/camera/image_color"
    if a.camera:
        topics.append((cam_topic, "sensor_msgs/msg/Image"))
    for topic, t in topics:
        tok = (f"@ros2_lv/{a.domain}/{zid}/0/{eid}/MP/%/%{ns}/robomaster/{topic.replace('/', '%')}/"
               f"{dds(t)}/{hf(t)}/::,10:,:,:,,")
        tokens.append(s.liveliness().declare_token(tok))
        gids[topic] = bytes((eid * 7 + i) % 256 for i in range(16))
        pubs[topic] = s.declare_publisher(rkey(topic, t))
        eid += 1
    dns = a.drone_namespace
    drone_cam = f"/{dns}/camera/image_color"
    drone_hash = None
    if a.drone_distro:
        drone_hash = HUMBLE_HASH if a.drone_distro == "humble" else H["sensor_msgs/msg/Image"]
        tokens.append(s.liveliness().declare_token(f"@ros2_lv/{a.domain}/{zid}/1/0/NN/%/%{dns}/robomaster"))
        tokens.append(s.liveliness().declare_token(
            f"@ros2_lv/{a.domain}/{zid}/1/{eid}/MP/%/%{dns}/robomaster/{drone_cam.replace('/', '%')}/"
            f"{dds('sensor_msgs/msg/Image')}/{drone_hash}/::,10:,:,:,,"))
        gids[drone_cam] = bytes((eid * 7 + i) % 256 for i in range(16))
        pubs[drone_cam] = s.declare_publisher(key(a.domain, drone_cam, "sensor_msgs/msg/Image", drone_hash))
        topics.append((drone_cam, "sensor_msgs/msg/Image"))
        eid += 1
    seqs = {t: 0 for t, _ in topics}

    def att(topic):
        seqs[topic] += 1
        return struct.pack("<qqB", seqs[topic], time.time_ns(), 16) + gids[topic]

    # The bridge's outputs, read back by a plain subscriber.
    safe_key = rkey(f"/{ns}/crossing/safe_to_cross", "std_msgs/msg/Bool")
    status_key = rkey(f"/{ns}/crossing/status", "std_msgs/msg/String")
    got = {"safe": [], "status": [], "bad": [], "seq": {}}
    lock = threading.Lock()

    def on_sample(sample):
        k = str(sample.key_expr)
        payload = bytes(sample.payload.to_bytes())
        at = sample.attachment
        with lock:
            if at is None:
                got["bad"].append(f"no attachment on {k}")
                return
            at = bytes(at.to_bytes())
            if len(at) != 33 or at[16] != 16:
                got["bad"].append(f"attachment of {len(at)} bytes on {k}")
                return
            seq, t_ns = struct.unpack("<qq", at[:16])
            last = got["seq"].get(k, 0)
            if seq <= last:
                got["bad"].append(f"sequence {seq} after {last} on {k}")
            got["seq"][k] = seq
            if payload[:4] != b"\x00\x01\x00\x00":
                got["bad"].append(f"encapsulation {payload[:4].hex()} on {k}")
                return
            try:
                if k == safe_key:
                    got["safe"].append(bool(ts.deserialize_cdr(payload, "std_msgs/msg/Bool").data))
                elif k == status_key:
                    got["status"].append(json.loads(ts.deserialize_cdr(payload, "std_msgs/msg/String").data))
                else:
                    got["bad"].append(f"unexpected key {k}")
            except Exception as e:  # noqa: BLE001 - any decoding error is a finding
                got["bad"].append(f"CDR of {k}: {e}")

    sub = s.declare_subscriber(f"{a.domain}/{ns}/crossing/**", on_sample)

    def bridge_tokens():
        out = []
        for r in s.liveliness().get(f"@ros2_lv/{a.domain}/**", timeout=2.0):
            if r.ok is not None:
                out.append(str(r.ok.key_expr))
        return [t for t in out if f"/{zid}/" not in t]

    # The on-demand camera: streams while another session subscribes to it.
    cam_mark = f"/MS/%/%{ns}/"
    cam_field = f"/{cam_topic.replace('/', '%')}/{dds('sensor_msgs/msg/Image')}/"
    demand = {"now": False, "first_s": None, "sent": 0}
    subs_seen = set()
    drone_field = f"/MS/%/"
    drone_tail = f"/{drone_cam.replace('/', '%')}/{dds('sensor_msgs/msg/Image')}/"
    drone_demand = {"sent": 0}
    drone_subs = set()

    def on_token(sample):
        k = str(sample.key_expr)
        if drone_hash and f"/{zid}/" not in k and drone_field in k and drone_tail in k:
            with lock:
                if sample.kind == zenoh.SampleKind.PUT:
                    drone_subs.add(k)
                else:
                    drone_subs.discard(k)
        if f"/{zid}/" in k or cam_mark not in k or cam_field not in k:
            return
        with lock:
            if sample.kind == zenoh.SampleKind.PUT:
                subs_seen.add(k)
            else:
                subs_seen.discard(k)
            demand["now"] = bool(subs_seen)
            if demand["now"] and demand["first_s"] is None:
                demand["first_s"] = time.time()

    tok_sub = s.liveliness().declare_subscriber(f"@ros2_lv/{a.domain}/**", on_token, history=True)

    # Wait for the bridge (its node token) before publishing.
    deadline = time.time() + a.wait_bridge
    theirs = []
    while time.time() < deadline:
        theirs = bridge_tokens()
        if any("/NN/" in t for t in theirs):
            break
        time.sleep(0.2)
    time.sleep(0.5)

    # Bad samples first: each must be refused and counted by the bridge.
    def range_msg(tns, frame, v):
        kw = dict(header=hts.types["std_msgs/msg/Header"](stamp=hts.types["builtin_interfaces/msg/Time"](
            sec=tns // 10**9, nanosec=tns % 10**9), frame_id=frame),
            radiation_type=1, field_of_view=0.35, min_range=0.05, max_range=10.0, range=v)
        if not humble:
            kw["variance"] = 0.0
        return bytes(hts.serialize_cdr(hts.types["sensor_msgs/msg/Range"](**kw), "sensor_msgs/msg/Range"))

    t0_topic = f"/{ns}/range_{tofs[0]}"
    rk = rkey(t0_topic, "sensor_msgs/msg/Range")
    s.put(rk, b"\x00\x01\x00\x00\x07", attachment=att(t0_topic))
    s.put(key(a.domain, t0_topic, "sensor_msgs/msg/Range", "RIHS01_" + "0" * 64),
          b"\x00\x01\x00\x00", attachment=att(t0_topic))
    s.put(rk, range_msg(time.time_ns(), "tof", 3.0))  # no attachment
    time.sleep(0.3)

    t0 = time.time()
    sent = {"ranges": 0, "poses": 0}
    next_range = t0
    next_pose = t0
    next_frame = t0
    mins = []
    while time.time() - t0 < a.seconds:
        now = time.time()
        d = max(0.3, 4.0 - 0.5 * (now - t0))
        if now >= next_range:
            tns = time.time_ns()
            vals = [d + 0.3, d, d + 0.1, d + 0.6]
            mins.append(min(vals[i] for i in tofs))
            for i in tofs:
                topic = f"/{ns}/range_{i}"
                m = range_msg(tns + i * 1_000_000, f"tof_{i}", vals[i])
                pubs[topic].put(m, attachment=att(topic))
                sent["ranges"] += 1
            next_range += 0.1
        if now >= next_pose:
            tns = time.time_ns()
            for topic, x in (("/optitrack/rm_w", 0.0), ("/optitrack/rm_c", d)):
                P = T["geometry_msgs/msg/Point"](x=x, y=0.0, z=0.0)
                Q = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
                m = T["geometry_msgs/msg/PoseStamped"](header=T["std_msgs/msg/Header"](stamp=stamp(tns), frame_id="world"),
                                                       pose=T["geometry_msgs/msg/Pose"](position=P, orientation=Q))
                pubs[topic].put(bytes(ts.serialize_cdr(m, "geometry_msgs/msg/PoseStamped")), attachment=att(topic))
                sent["poses"] += 1
            next_pose += 1 / 30
        if (a.camera or drone_hash) and now >= next_frame:
            with lock:
                on = demand["now"] and a.camera
            if on:
                m = camera_frame(time.time_ns(), demand["sent"])
                pubs[cam_topic].put(bytes(ts.serialize_cdr(m, "sensor_msgs/msg/Image")), attachment=att(cam_topic))
                demand["sent"] += 1
            if drone_hash:
                with lock:
                    on = bool(drone_subs)
                if on:
                    m = camera_frame(time.time_ns(), drone_demand["sent"])
                    pubs[drone_cam].put(bytes(ts.serialize_cdr(m, "sensor_msgs/msg/Image")), attachment=att(drone_cam))
                    drone_demand["sent"] += 1
            next_frame += 0.2
        time.sleep(0.002)
    time.sleep(0.5)
    theirs = bridge_tokens()
    with lock:
        summary = {
            "zid": zid,
            "sent": sent,
            "range_minima": mins,
            "safe": len(got["safe"]),
            "safe_true": sum(got["safe"]),
            "status": len(got["status"]),
            "status_sample": got["status"][-1] if got["status"] else None,
            "verdicts": sorted({x.get("verdict") for x in got["status"]}),
            "cross_count": sum(1 for x in got["status"] if x.get("verdict") == "CROSS"),
            "bad": got["bad"][:20],
            "bad_count": len(got["bad"]),
            "bridge_tokens": theirs,
            "safe_key": safe_key,
            "status_key": status_key,
            "distro": a.distro,
            "camera_frames_sent": demand["sent"],
            "camera_subscribers": sorted(subs_seen),
            "drone_camera_frames_sent": drone_demand["sent"],
            "drone_camera_subscribers": sorted(drone_subs),
        }
    print(json.dumps(summary), flush=True)
    sub.undeclare()
    tok_sub.undeclare()
    for t in tokens:
        t.undeclare()
    s.close()


if __name__ == "__main__":
    sys.exit(main())
