#!/usr/bin/env python3
"""Check a bag left by `vsr launch` with rosbags (an independent reader).

Usage: check_bag.py BAG_DIR SUMMARY_JSON
SUMMARY_JSON is the recorder's one-line summary ({"messages": n, "topics": {topic: n}, ...}).
Checks: the directory opens (metadata.yaml + mcap); every topic the recorder counted has that many
messages in rosbags; the live robot (/vsr/robot_state, /clock) and the optimiser's progress were
recorded, and the terrain report / gait exchange; robot states decode from the bag's own schemas. Prints one line per check; exits 1 on any failure.
"""
import json
import pathlib
import sys

from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader

failed = 0


def check(ok, what):
    global failed
    print(("PASS " if ok else "FAIL ") + what)
    if not ok:
        failed += 1


bag = pathlib.Path(sys.argv[1])
summary = json.loads(sys.argv[2])
with Reader(bag) as r:
    counts = {}
    for c in r.connections:
        counts[c.topic] = counts.get(c.topic, 0) + c.msgcount
    check(r.message_count == summary["messages"],
          f"rosbags reads {r.message_count} messages, the recorder wrote {summary['messages']}")
    for topic, n in summary["topics"].items():
        check(counts.get(topic) == n, f"{topic}: {counts.get(topic)} in the bag, {n} written")
for topic in ["/vsr/robot_state", "/clock", "/vsr/optimisation_progress"]:
    check(counts.get(topic, 0) > 0, f"{topic} recorded ({counts.get(topic, 0)} messages)")
check(counts.get("/vsr/gait", 0) >= 1 and counts.get("/vsr/terrain", 0) >= 1,
      "the launcher's terrain report and the repertoire's gait for the live robot recorded")
events = [t for t in counts if t.endswith("/_service_event")]
print(f"INFO service-event topics: {events or 'none (the nodes do not publish service events yet)'}")
with AnyReader([bag]) as r:
    conns = [c for c in r.connections if c.topic == "/vsr/robot_state"]
    decoded = 0
    for conn, _, raw in r.messages(connections=conns):
        msg = r.deserialize(raw, conn.msgtype)
        decoded += 1
        if decoded == 1:
            check(len(msg.voxels) > 0, f"first RobotState decodes ({len(msg.voxels)} voxels)")
    check(decoded == counts.get("/vsr/robot_state"), f"{decoded} RobotState messages decoded")
print(f"{failed} failed")
sys.exit(1 if failed else 0)
