"""Cyclone DDS peer for the vsr-ros plumbing demo (see run_plumbing.sh)."""

import os
import time
from dataclasses import dataclass

from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as t

from rospeer import Clock, Peer, StringMsg, check, finish, info, take_for, wait_matched

NS, NODE = "/vsr_interop", "plumb"
SERVICE = f"{NS}/{NODE}/add_two_ints"


@dataclass
class AddReq(IdlStruct, typename="example_interfaces::srv::dds_::AddTwoInts_Request_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    a: t.int64 = 0
    b: t.int64 = 0


@dataclass
class AddRep(IdlStruct, typename="example_interfaces::srv::dds_::AddTwoInts_Response_"):
    client_guid: t.uint64 = 0
    seq: t.int64 = 0
    sum: t.int64 = 0


@dataclass
class AddReqTruncated(IdlStruct, typename="example_interfaces::srv::dds_::AddTwoInts_Request_"):
    """A request cut short: header only, no payload."""
    client_guid: t.uint64 = 0


@dataclass
class AddReqEnhanced(IdlStruct, typename="example_interfaces::srv::dds_::AddTwoInts_Request_"):
    """What an Enhanced-mapping (Fast DDS) client sends: no header; 4 bytes short for Cyclone."""
    a: t.int32 = 0


def main():
    dom = int(os.environ["ROS_DOMAIN_ID"])
    peer = Peer(dom)
    disc = peer.discovery_reader()
    greet = peer.reader(f"{NS}/{NODE}/greeting", StringMsg)
    clock = peer.reader("/clock", Clock, best_effort=True, depth=1)
    rosout = peer.rosout_reader()
    client = peer.client(SERVICE, AddReq, AddRep)

    nodes = set()
    end = time.monotonic() + 20
    while time.monotonic() < end and (NS, NODE) not in nodes:
        for s in disc.take(N=50):
            for n in s.node_entities_info_seq:
                nodes.add((n.node_namespace, n.node_name))
        time.sleep(0.05)
    check("discovery", (NS, NODE) in nodes, f"ros_discovery_info nodes={sorted(nodes)}")

    got = take_for(greet, 15, want=3)
    check("remap+params", len(got) >= 3 and all(g.data.startswith("bonjour ") for g in got),
          f"{len(got)} greetings on {NS}/{NODE}/greeting, first={got[0].data if got else None!r}")

    ticks = take_for(clock, 15, want=3)
    stamps = [c.clock.sec + c.clock.nanosec * 1e-9 for c in ticks]
    check("clock", len(stamps) >= 3 and stamps == sorted(stamps) and stamps[-1] > 0,
          f"rosgraph_msgs/Clock stamps={stamps}")

    logs = take_for(rosout, 10, want=1, pred=lambda lg: lg.name == NODE and "mapping Cyclone" in lg.msg)
    check("rosout", len(logs) == 1, f"{logs[0].msg!r} level={logs[0].level}" if logs else "no Log")

    check("service-match", client.wait_for_service(20), SERVICE)
    rep, dt = client.call(a=2, b=5)
    check("service", rep is not None and rep.sum == 21,
          f"AddTwoInts(2,5) with factor 3 -> {rep.sum if rep else None} in {dt * 1e3:.1f} ms")

    # Undecodable requests from two other participants; the node must log and keep serving.
    for cls, fields in ((AddReqTruncated, {"client_guid": 7}), (AddReqEnhanced, {"a": 1})):
        from cyclonedds.domain import DomainParticipant
        from cyclonedds.pub import DataWriter
        from cyclonedds.topic import Topic
        from rospeer import qos_default
        dp = DomainParticipant(dom)
        w = DataWriter(dp, Topic(dp, "rq" + SERVICE + "Request", cls), qos=qos_default())
        if wait_matched(w, 15, cls.__name__):
            for _ in range(3):
                w.write(cls(**fields))
            time.sleep(0.5)
        info(f"sent 3 bad {cls.__name__} requests")
    rep, dt = client.call(a=-4, b=1)
    check("service-after-bad", rep is not None and rep.sum == -9,
          f"AddTwoInts(-4,1) -> {rep.sum if rep else None} in {dt * 1e3:.1f} ms")
    finish()


if __name__ == "__main__":
    main()
