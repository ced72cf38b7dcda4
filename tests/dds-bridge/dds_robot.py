#!/usr/bin/env python3
"""The wheelchair robot's side of the DDS interop test (tests/tests/dds_bridge.rs):
real DDS participants from the `cyclonedds` package (PyPI 11.0.1), nothing of
the project.

Publishes robomaster_ros's ToF ranges (`rt/<ns>/range_0..3`,
`sensor_msgs::msg::dds_::Range_`, Jazzy layout with `variance`) at 10 Hz for
a car that waits far, approaches, stands close, leaves, and then jumps
between far and close `--cycles` times; its camera stream
(`rt/<ns>/camera/image_color`, `sensor_msgs::msg::dds_::Image_`, bgr8,
320x180 at 5 Hz: a drawn road with the car's box, larger when it is close),
on demand as robomaster_ros's ON_DEMAND camera: a frame only while the
writer counts a matched reader; subscribes to the decision topics
(`rt/<ns>/crossing/safe_to_cross` std_msgs Bool, `rt/<ns>/crossing/status`
std_msgs String) as the ROS 2 node `/<ns>/robomaster`, announced on
`ros_discovery_info` as rmw_cyclonedds announces a node (the plugin routes
only the endpoints of such nodes). A second participant, the motion
tracker's node `/optitrack`, publishes both robots' poses
(`rt/optitrack/<ns>`, `rt/optitrack/rm_c`,
`geometry_msgs::msg::dds_::PoseStamped_`) at 10 Hz with the ranges' stamps,
the car at the ranges' distance ahead of the wheelchair along x. Lists the DDS endpoints
of the other participants (the builtin DCPSPublication /
DCPSSubscription topics) and their nodes (`ros_discovery_info`).

Prints one JSON line: the phases (name, first and last publish time, the
distance), every decision received (receive time in wall-clock ns, value),
every status text, the frames and poses sent (with the camera writer's
matched-reader count at each frame and when it first counted one), the
endpoints and nodes seen, and the round trips: for each cycle whose last
decision before its first close sample was true, the time from publishing
that sample to receiving the first false.

The DDS configuration (loopback only, no multicast) comes from
`CYCLONEDDS_URI` in the environment.
"""

import argparse
import json
import sys
import threading
import time
import uuid
from dataclasses import dataclass

from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription
from cyclonedds.core import Listener, Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.internal import InvalidSample
from cyclonedds.idl.types import array, float32, float64, int32, sequence, uint8, uint32
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
class Range(IdlStruct, typename="sensor_msgs::msg::dds_::Range_"):
    header: Header
    radiation_type: uint8
    field_of_view: float32
    min_range: float32
    max_range: float32
    range: float32
    variance: float32


@dataclass
class Image(IdlStruct, typename="sensor_msgs::msg::dds_::Image_"):
    header: Header
    height: uint32
    width: uint32
    encoding: str
    is_bigendian: uint8
    step: uint32
    data: sequence[uint8]


@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@dataclass
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header
    pose: Pose


@dataclass
class Bool(IdlStruct, typename="std_msgs::msg::dds_::Bool_"):
    data: bool


@dataclass
class String(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    data: str


@dataclass
class Gid(IdlStruct, typename="rmw_dds_common::msg::dds_::Gid_"):
    data: array[uint8, 16]  # Iron and later (Humble: char[24])


@dataclass
class NodeEntitiesInfo(IdlStruct, typename="rmw_dds_common::msg::dds_::NodeEntitiesInfo_"):
    node_namespace: str
    node_name: str
    reader_gid_seq: sequence[Gid]
    writer_gid_seq: sequence[Gid]


@dataclass
class ParticipantEntitiesInfo(IdlStruct, typename="rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"):
    gid: Gid
    node_entities_info_seq: sequence[NodeEntitiesInfo]


# rmw_dds_common's graph topic: a ROS 2 node on DDS lists its readers and
# writers there; zenoh-plugin-ros2dds routes only entities of such nodes.
DISCOVERY_TOPIC = "ros_discovery_info"
DISCOVERY_QOS = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.Durability.TransientLocal,
    Policy.History.KeepLast(1),
)
# The reader keeps one sample of every participant (the topic has no key).
DISCOVERY_READER_QOS = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.Durability.TransientLocal,
    Policy.History.KeepLast(64),
)


def gid(entity):
    return Gid(data=list(entity.guid.bytes))


# ROS 2's default QoS (rmw_qos_profile_default): reliable, volatile, keep last 10.
QOS = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.Durability.Volatile,
    Policy.History.KeepLast(10),
)
PERIOD_S = 0.1  # robomaster_ros modules/tof.py: 10 Hz
# robomaster_ros modules/camera.py: raw frames, queue 1.
CAMERA_QOS = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.Durability.Volatile,
    Policy.History.KeepLast(1),
)
# Half robomaster_ros's 640x360: cyclonedds packs a sequence[uint8] element by
# element (about 100 ms for 640x360 here, 25 ms for 320x180), holding the GIL.
WIDTH, HEIGHT = 320, 180
FRAME_EVERY = 2  # a frame every second range tick: 5 Hz
WHEELCHAIR_AT = (1.0, 2.0, 0.0)  # the tracker's frame (m); the car ahead along x


class Decisions(Listener):
    """Every sample of one decision topic with its receive time."""

    def __init__(self, sink, convert):
        super().__init__()
        self.sink, self.convert = sink, convert
        self.lock = threading.Lock()

    def on_data_available(self, reader):
        now = time.time_ns()
        for s in reader.take(N=64):
            if isinstance(s, InvalidSample):  # a writer left: no data
                continue
            with self.lock:
                self.sink.append([now, self.convert(s)])


def uuid_of(g):
    return uuid.UUID(bytes=bytes(g.data))


def background():
    """Sky over a grey road, 8-bit BGR rows."""
    sky, road = bytes((230, 200, 150)) * WIDTH, bytes((90, 90, 90)) * WIDTH
    return sky * (HEIGHT // 2) + road * (HEIGHT - HEIGHT // 2)


def frame(bg, dist):
    """The road with the car's red box, its width inversely proportional to `dist`."""
    img = bytearray(bg)
    half = int(min(WIDTH // 2 - 1, 24.0 / max(dist, 0.1)))
    top, bottom = HEIGHT // 2 - half // 2, min(HEIGHT, HEIGHT // 2 + half)
    row = bytes((30, 30, 200)) * (2 * half)
    for y in range(top, bottom):
        o = (y * WIDTH + WIDTH // 2 - half) * 3
        img[o:o + len(row)] = row
    return bytes(img)


def stamp_at(ns):
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def node_info(participant, namespace, name, readers, writers):
    return ParticipantEntitiesInfo(gid=gid(participant), node_entities_info_seq=[NodeEntitiesInfo(
        node_namespace=namespace, node_name=name,
        reader_gid_seq=[gid(r) for r in readers], writer_gid_seq=[gid(w) for w in writers])])


def pose(stamp, frame_id, xyz):
    return PoseStamped(header=Header(stamp=stamp, frame_id=frame_id),
                       pose=Pose(position=Point(*xyz), orientation=Quaternion(0.0, 0.0, 0.0, 1.0)))


def plan(a):
    """The car: (phase, distance in m, seconds) in publishing order."""
    steps = [("far", a.far_m, a.far_s)]
    n = max(1, int((a.far_m - a.close_m) / a.approach_mps / PERIOD_S))
    for i in range(1, n + 1):
        steps.append(("approach", a.far_m - (a.far_m - a.close_m) * i / n, PERIOD_S))
    steps += [("close", a.close_m, a.close_s), ("far_again", a.far_m, a.far_s)]
    for c in range(a.cycles):
        steps += [(f"cycle{c}_close", a.close_m, 0.3), (f"cycle{c}_far", a.far_m, 1.2)]
    return steps


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--domain", type=int, required=True)
    p.add_argument("--ns", default="rm_w")
    p.add_argument("--car", default="rm_c", help="the car robot's name on the tracker")
    p.add_argument("--far-m", type=float, default=6.0)
    p.add_argument("--close-m", type=float, default=0.4)
    p.add_argument("--far-s", type=float, default=3.0)
    p.add_argument("--close-s", type=float, default=1.5)
    p.add_argument("--approach-mps", type=float, default=2.0)
    p.add_argument("--cycles", type=int, default=12)
    p.add_argument("--match-timeout-s", type=float, default=30.0)
    a = p.parse_args()

    dp = DomainParticipant(a.domain)
    writers = []
    for i in range(4):
        t = Topic(dp, f"rt/{a.ns}/range_{i}", Range, qos=QOS)
        writers.append(DataWriter(dp, t, qos=QOS))
    camera = DataWriter(dp, Topic(dp, f"rt/{a.ns}/camera/image_color", Image, qos=CAMERA_QOS),
                        qos=CAMERA_QOS)
    got = {"safe": [], "status": []}
    readers = [
        DataReader(dp, Topic(dp, f"rt/{a.ns}/crossing/safe_to_cross", Bool, qos=QOS), qos=QOS,
                   listener=Decisions(got["safe"], lambda s: bool(s.data))),
        DataReader(dp, Topic(dp, f"rt/{a.ns}/crossing/status", String, qos=QOS), qos=QOS,
                   listener=Decisions(got["status"], lambda s: s.data)),
    ]
    # The node, as rmw_cyclonedds announces one (robomaster_ros's node in /<ns>).
    graph = Topic(dp, DISCOVERY_TOPIC, ParticipantEntitiesInfo, qos=DISCOVERY_QOS)
    graph_w = DataWriter(dp, graph, qos=DISCOVERY_QOS)
    graph_r = DataReader(dp, graph, qos=DISCOVERY_READER_QOS)
    graph_w.write(node_info(dp, f"/{a.ns}", "robomaster", readers, writers + [camera]))

    # The motion tracker: a participant and node of its own.
    tracker = DomainParticipant(a.domain)
    poses = [DataWriter(tracker, Topic(tracker, f"rt/optitrack/{robot}", PoseStamped, qos=QOS), qos=QOS)
             for robot in (a.ns, a.car)]
    tracker_graph = Topic(tracker, DISCOVERY_TOPIC, ParticipantEntitiesInfo, qos=DISCOVERY_QOS)
    tracker_graph_w = DataWriter(tracker, tracker_graph, qos=DISCOVERY_QOS)
    tracker_graph_w.write(node_info(tracker, "/", "optitrack", [], poses))
    own = {str(dp.guid), str(tracker.guid)}
    pub_info = BuiltinDataReader(dp, BuiltinTopicDcpsPublication)
    sub_info = BuiltinDataReader(dp, BuiltinTopicDcpsSubscription)

    # Bounded wait: the bridge's DDS readers of every range and pose topic and its
    # DDS writers of both decision topics matched ours, and a first
    # decision arrived (the bridge routes once it has read our node's graph).
    deadline = time.time() + a.match_timeout_s
    matched = False
    while time.time() < deadline:
        w_ok = all(w.get_publication_matched_status().current_count > 0 for w in writers + poses)
        r_ok = all(r.get_subscription_matched_status().current_count > 0 for r in readers)
        if w_ok and r_ok and got["safe"]:
            matched = True
            break
        time.sleep(0.05)
    matched_at = time.time_ns()

    phases = []
    frames = []  # [publish ns, the camera writer's matched readers]
    camera_matched_ns = None
    poses_sent = 0
    bg = background()
    tick = 0
    t_next = time.time()
    for name, dist, secs in (plan(a) if matched else []):
        first = None
        for _ in range(max(1, round(secs / PERIOD_S))):
            time.sleep(max(0.0, t_next - time.time()))
            t_next += PERIOD_S
            # ON_DEMAND: a frame only while a reader is matched; written before
            # the tick's ranges so that its serialisation delays no decision.
            subscribers = camera.get_publication_matched_status().current_count
            if subscribers > 0 and camera_matched_ns is None:
                camera_matched_ns = time.time_ns()
            if subscribers > 0 and tick % FRAME_EVERY == 0:
                fns = time.time_ns()
                camera.write(Image(header=Header(stamp=stamp_at(fns), frame_id="camera_optical_link"),
                                   height=HEIGHT, width=WIDTH, encoding="bgr8", is_bigendian=0,
                                   step=WIDTH * 3, data=frame(bg, dist)))
                frames.append([fns, subscribers])
            tns = time.time_ns()
            stamp = stamp_at(tns)
            for i, w in enumerate(writers):
                w.write(Range(header=Header(stamp=stamp, frame_id=f"tof_{i}"), radiation_type=1,
                              field_of_view=0.35, min_range=0.1, max_range=10.0,
                              range=dist + 0.01 * i, variance=0.0))
            x, y, z = WHEELCHAIR_AT
            poses[0].write(pose(stamp, "world", (x, y, z)))
            poses[1].write(pose(stamp, "world", (x + dist, y, z)))
            poses_sent += 1
            tick += 1
            first = tns if first is None else first
            last = tns
        phases.append({"name": name, "distance_m": dist, "first_ns": first, "last_ns": last})
    time.sleep(0.5)

    def endpoints(reader):
        return [{"topic": s.topic_name, "type": s.type_name, "participant": str(s.participant_key),
                 "key": str(s.key)}
                for s in reader.read(N=1000) if str(s.participant_key) not in own]

    def nodes():
        """The other participants' ROS 2 nodes (ros_discovery_info), endpoints by GUID."""
        out = []
        for s in graph_r.read(N=100):
            if isinstance(s, InvalidSample) or str(uuid_of(s.gid)) in own:
                continue
            for n in s.node_entities_info_seq:
                out.append({"namespace": n.node_namespace, "name": n.node_name,
                            "writers": [str(uuid_of(g)) for g in n.writer_gid_seq],
                            "readers": [str(uuid_of(g)) for g in n.reader_gid_seq]})
        return out

    safe = sorted(got["safe"])
    rtt = []
    for ph in phases:
        if not (ph["name"].startswith("cycle") and ph["name"].endswith("_close")):
            continue
        t = ph["first_ns"]
        before = [v for (r, v) in safe if r < t]
        after = [r for (r, v) in safe if r >= t and not v]
        if before and before[-1] and after:
            rtt.append((after[0] - t) / 1e6)
    print(json.dumps({
        "matched": matched,
        "matched_at_ns": matched_at,
        "phases": phases,
        "safe": safe,
        "status": sorted(got["status"]),
        "publications": endpoints(pub_info),
        "subscriptions": endpoints(sub_info),
        "nodes": nodes(),
        "rtt_ms": rtt,
        "frames": frames,
        "camera_matched_ns": camera_matched_ns,
        "poses_sent": poses_sent,
    }), flush=True)
    return 0 if matched else 3


if __name__ == "__main__":
    sys.exit(main())
