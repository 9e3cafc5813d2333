"""A ROS 2 peer on plain Cyclone DDS (Python `cyclonedds`), behaving as rmw_cyclonedds_cpp does.

Topic names `rt/...`, service names `rq/...Request` / `rr/...Reply`, type names
`pkg::msg::dds_::Name_`, the Cyclone request header `{uint64 client guid, int64 seq}` in front
of each request and reply, ROS default QoS (reliable, volatile, keep-last 10) with XCDR1 forced
(RustDDS accepts only plain CDR). CYCLONEDDS_URI is set by the runner and pins `lo`.

Every loop here is bounded in time; results are printed as `PASS name: ...` / `FAIL name: ...`
lines and counted, and `finish()` exits non-zero if any check failed.
"""

import random
import sys
import time
from dataclasses import dataclass, field

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as t
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

RESULTS = {"pass": 0, "fail": 0}


def check(name, cond, detail=""):
    """Records and prints one check."""
    RESULTS["pass" if cond else "fail"] += 1
    print(f"{'PASS' if cond else 'FAIL'} {name}: {detail}", flush=True)
    return cond


def info(msg):
    print(f"INFO {msg}", flush=True)


def finish():
    """Prints the summary line and exits 1 if anything failed (or nothing was checked)."""
    p, f = RESULTS["pass"], RESULTS["fail"]
    print(f"{p} passed, {f} failed", flush=True)
    sys.exit(0 if f == 0 and p > 0 else 1)


def qos_default(transient_local=False, best_effort=False, depth=10):
    """ROS default QoS with XCDR1 forced."""
    pols = [
        Policy.Reliability.BestEffort if best_effort else Policy.Reliability.Reliable(duration(seconds=1)),
        Policy.Durability.TransientLocal if transient_local else Policy.Durability.Volatile,
        Policy.History.KeepLast(depth),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    ]
    return Qos(*pols)


# ---- builtin / std types ----------------------------------------------------------------------

@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: t.int32 = 0
    nanosec: t.uint32 = 0


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
class StringMsg(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    data: str = ""


@dataclass
class Clock(IdlStruct, typename="rosgraph_msgs::msg::dds_::Clock_"):
    clock: Time = field(default_factory=Time)


@dataclass
class Log(IdlStruct, typename="rcl_interfaces::msg::dds_::Log_"):
    stamp: Time = field(default_factory=Time)
    level: t.uint8 = 0
    name: str = ""
    msg: str = ""
    file: str = ""
    function: str = ""
    line: t.uint32 = 0


@dataclass
class Gid(IdlStruct, typename="rmw_dds_common::msg::dds_::Gid_"):
    data: t.array[t.uint8, 16] = field(default_factory=lambda: [0] * 16)


@dataclass
class NodeEntitiesInfo(IdlStruct, typename="rmw_dds_common::msg::dds_::NodeEntitiesInfo_"):
    node_namespace: str = ""
    node_name: str = ""
    reader_gid_seq: t.sequence[Gid] = field(default_factory=list)
    writer_gid_seq: t.sequence[Gid] = field(default_factory=list)


@dataclass
class ParticipantEntitiesInfo(IdlStruct, typename="rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"):
    gid: Gid = field(default_factory=Gid)
    node_entities_info_seq: t.sequence[NodeEntitiesInfo] = field(default_factory=list)


@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: t.float64 = 0.0
    y: t.float64 = 0.0
    z: t.float64 = 0.0


# ---- participant helpers ----------------------------------------------------------------------

class Peer:
    """One Cyclone participant acting as a ROS 2 node."""

    def __init__(self, domain_id):
        self.dp = DomainParticipant(domain_id)
        self._topics = {}

    def topic(self, dds_name, typ):
        key = (dds_name, typ.__name__)
        if key not in self._topics:
            self._topics[key] = Topic(self.dp, dds_name, typ)
        return self._topics[key]

    def reader(self, ros_name, typ, **qos):
        return DataReader(self.dp, self.topic("rt" + ros_name, typ), qos=qos_default(**qos))

    def writer(self, ros_name, typ, **qos):
        return DataWriter(self.dp, self.topic("rt" + ros_name, typ), qos=qos_default(**qos))

    def discovery_reader(self):
        return DataReader(
            self.dp,
            self.topic("ros_discovery_info", ParticipantEntitiesInfo),
            qos=qos_default(transient_local=True, depth=100),
        )

    def rosout_reader(self):
        return DataReader(self.dp, self.topic("rt/rosout", Log), qos=qos_default(transient_local=True, depth=1000))

    def client(self, service, req_type, rep_type):
        return CycloneClient(self, service, req_type, rep_type)


def wait_matched(entity, timeout_s, what):
    """Waits until a reader/writer has at least one match."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        st = entity.get_subscription_matched_status() if isinstance(entity, DataReader) \
            else entity.get_publication_matched_status()
        if st.current_count > 0:
            return True
        time.sleep(0.05)
    info(f"{what}: no match after {timeout_s}s")
    return False


def take_for(reader, timeout_s, want=1, pred=lambda s: True):
    """Takes samples for up to `timeout_s` until `want` samples satisfying `pred` arrived."""
    got = []
    end = time.monotonic() + timeout_s
    while time.monotonic() < end and len(got) < want:
        for s in reader.take(N=100):
            if s is not None and pred(s):
                got.append(s)
        time.sleep(0.02)
    return got


class CycloneClient:
    """A ROS 2 service client with the Cyclone mapping (header {guid, seq} before the payload).

    `req_type`/`rep_type` are IdlStructs whose first two fields are `client_guid: uint64` and
    `seq: int64`, with the rmw type names `pkg::srv::dds_::Srv_Request_` / `_Response_`.
    """

    def __init__(self, peer, service, req_type, rep_type):
        self.service = service
        self.req_type = req_type
        self.writer = DataWriter(peer.dp, peer.topic("rq" + service + "Request", req_type), qos=qos_default())
        self.reader = DataReader(peer.dp, peer.topic("rr" + service + "Reply", rep_type), qos=qos_default())
        self.guid = random.getrandbits(63)
        self.seq = 0

    def wait_for_service(self, timeout_s=20):
        ok_w = wait_matched(self.writer, timeout_s, self.service + " request writer")
        ok_r = wait_matched(self.reader, timeout_s, self.service + " reply reader")
        # Our side sees the match first; give the server's reply writer time to match our reader
        # too, or the first reply is sent to nobody (the usual ROS 2 service-discovery race).
        time.sleep(0.5)
        return ok_w and ok_r

    def call(self, timeout_s=30, **fields):
        """Sends one request; returns (reply or None, seconds)."""
        self.seq += 1
        req = self.req_type(client_guid=self.guid, seq=self.seq, **fields)
        t0 = time.monotonic()
        self.writer.write(req)
        end = t0 + timeout_s
        while time.monotonic() < end:
            for s in self.reader.take(N=16):
                if s is not None and s.client_guid == self.guid:
                    # ros2-client echoes the header bytes; seq comes back as sent.
                    return s, time.monotonic() - t0
            time.sleep(0.0002)
        return None, time.monotonic() - t0
