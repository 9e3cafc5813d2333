#!/usr/bin/env python3
"""Check a bag left by `vsr launch` with rosbags (an independent reader).

Usage: check_bag.py BAG_DIR SUMMARY_JSON [EXPECT_JSON]
SUMMARY_JSON is the recorder's one-line summary ({"messages": n, "topics": {topic: n}, ...}).
EXPECT_JSON (default: the first e2e run's) says what the run did:
  {"nonempty": [topic, ...],         # topics with at least one message
   "latched": true,                  # the launcher's terrain report and the repertoire's gait
   "server_calls": {service: n},     # exactly n REQUEST_RECEIVED and n RESPONSE_SENT events
   "client_calls": {service: n},     # exactly n REQUEST_SENT and n RESPONSE_RECEIVED events, and
                                     # n calls with all four (client gid + sequence number)
   "info_calls": [service, ...]}     # event kinds printed, not checked
Checks: the directory opens (metadata.yaml + mcap); every topic the recorder counted has that many
messages in rosbags; robot states decode from the bag's own schemas; the service events (decoded
with a rosbags typestore built from each event channel's own schema, since AnyReader cannot read
`pkg/srv/X_Event`) are those of the calls the run made. Prints one line per check; exits 1 on any
failure.
"""
import json
import pathlib
import sys
from collections import Counter

from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader

failed = 0
KINDS = {0: "REQUEST_SENT", 1: "REQUEST_RECEIVED", 2: "RESPONSE_SENT", 3: "RESPONSE_RECEIVED"}
EVENT = "/_service_event"


def check(ok, what):
    global failed
    print(("PASS " if ok else "FAIL ") + what)
    if not ok:
        failed += 1


bag = pathlib.Path(sys.argv[1])
summary = json.loads(sys.argv[2])
expect = json.loads(sys.argv[3]) if len(sys.argv) > 3 else {
    "nonempty": ["/vsr/robot_state", "/clock", "/vsr/optimisation_progress"],
    "latched": True,
}
with Reader(bag) as r:
    counts = {}
    for c in r.connections:
        counts[c.topic] = counts.get(c.topic, 0) + c.msgcount
    check(r.message_count == summary["messages"],
          f"rosbags reads {r.message_count} messages, the recorder wrote {summary['messages']}")
    for topic, n in summary["topics"].items():
        check(counts.get(topic) == n, f"{topic}: {counts.get(topic)} in the bag, {n} written")
for topic in expect.get("nonempty", []):
    check(counts.get(topic, 0) > 0, f"{topic} recorded ({counts.get(topic, 0)} messages)")
if expect.get("latched"):
    check(counts.get("/vsr/gait", 0) >= 1 and counts.get("/vsr/terrain", 0) >= 1,
          "the launcher's terrain report and the repertoire's gait for the live robot recorded")
with AnyReader([bag]) as r:
    conns = [c for c in r.connections if c.topic == "/vsr/robot_state"]
    decoded = 0
    for conn, _, raw in r.messages(connections=conns) if conns else []:
        msg = r.deserialize(raw, conn.msgtype)
        decoded += 1
        if decoded == 1:
            check(len(msg.voxels) > 0, f"first RobotState decodes ({len(msg.voxels)} voxels)")
    check(decoded == counts.get("/vsr/robot_state", 0), f"{decoded} RobotState messages decoded")

# Service events: kinds per service, and calls by (client gid, sequence number).
events = sorted(t for t in counts if t.endswith(EVENT))
print(f"INFO service-event topics: {events}")
kinds, calls = {}, {}
if events:
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    from rosbags.typesys.msg import normalize_msgtype
    with AnyReader([bag]) as ar:
        store = get_typestore(Stores.EMPTY)
        conns = [c for c in ar.connections if c.topic in events]
        for conn in conns:
            types = get_types_from_msg(conn.msgdef.data, conn.msgtype)
            store.register({k: v for k, v in types.items() if k not in store.fielddefs})
        for conn, _t, raw in ar.messages(connections=conns):
            ev = store.deserialize_cdr(raw, normalize_msgtype(conn.msgtype))
            service = conn.topic[: -len(EVENT)]
            k = int(ev.info.event_type)
            kinds.setdefault(service, Counter())[k] += 1
            key = (bytes(int(x) for x in ev.info.client_gid), int(ev.info.sequence_number))
            calls.setdefault(service, {}).setdefault(key, set()).add(k)


def kinds_of(service):
    c = kinds.get(service, Counter())
    return ", ".join(f"{KINDS[k]} {c[k]}" for k in sorted(KINDS)) or "none"


for service, n in expect.get("server_calls", {}).items():
    c = kinds.get(service, Counter())
    check(c[1] == n and c[2] == n,
          f"{service}: the server's events of {n} calls (REQUEST_RECEIVED and RESPONSE_SENT {n} each): {kinds_of(service)}")
for service, n in expect.get("client_calls", {}).items():
    c = kinds.get(service, Counter())
    complete = sum(1 for k in calls.get(service, {}).values() if k == {0, 1, 2, 3})
    check(c[0] == n and c[3] == n and complete == n,
          f"{service}: our client's events of {n} calls (REQUEST_SENT and RESPONSE_RECEIVED {n} each), "
          f"{complete} calls with all four events: {kinds_of(service)}")
for service in expect.get("info_calls", []):
    print(f"INFO {service}: {kinds_of(service)}")
print(f"{failed} failed")
sys.exit(1 if failed else 0)
