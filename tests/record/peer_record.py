#!/usr/bin/env python3
"""Cyclone DDS peer and bag checks for the recorder tests (see run_*.sh).

Modes:
  calls N                 call /vsr/sim_0/evaluate N times (rmw_cyclonedds mapping)
  listen OUT SECS [IDLE]  subscribe /vsr/robot_state and /vsr/markers for at most SECS seconds
                          (stop IDLE s after the last sample once one arrived); write the samples
                          in arrival order (receive time, stamp, sim_time) to OUT as JSON
  replay BAG OUT          the listener's robot_state/markers must equal the bag's, same order
  kill BAG OUT KILL_NS    every robot_state the listener got more than 1 s before KILL_NS is in
                          the recovered bag, and every bag message decodes
  terrain READY GO SECS   publish TerrainReport "spiky" on /vsr/terrain latched (reliable,
                          transient local, keep last 1, as `vsr launch` does), touch READY; when
                          GO exists, publish "valley" from a volatile writer (as `vsr call
                          report-terrain` does) once two readers matched it (the sim node and the
                          recorder); stay at most SECS s
Every loop is bounded; prints PASS/FAIL lines and exits 1 on any failure.
"""
import json
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "interop"))


def robot_key(stamp_sec, stamp_nsec, sim_time):
    return [int(stamp_sec), int(stamp_nsec), float(sim_time)]


def marker_key(m):
    if not m:
        return [0, 0, 0]
    return [int(m[0].header.stamp.sec), int(m[0].header.stamp.nanosec), len(m)]


def valid(s):
    """A data sample (not None, not Cyclone's InvalidSample for a writer that went away)."""
    return s is not None and type(s).__name__ != "InvalidSample"


def mode_calls(n):
    from rospeer import Peer, check, finish
    from vsr_types import EvaluateRep, EvaluateReq, Gait
    peer = Peer(int(os.environ["ROS_DOMAIN_ID"]))
    cl = peer.client("/vsr/sim_0/evaluate", EvaluateReq, EvaluateRep)
    check("match-evaluate", cl.wait_for_service(20), cl.service)
    for i in range(n):
        rep, dt = cl.call(timeout_s=20, terrain="flat", duration=0.5,
                          gaits=[Gait(genes=[0.87, 0.77, 0.18, 0.10, 0.41 + 0.01 * i])])
        check(f"evaluate-{i}", rep is not None and rep.ok, f"{rep.message if rep else 'no reply'} in {dt:.3f}s")
    finish()


def mode_listen(out, secs, idle):
    from rospeer import Peer, info
    from vsr_types import MarkerArray, RobotState
    peer = Peer(int(os.environ["ROS_DOMAIN_ID"]))
    robot = peer.reader("/vsr/robot_state", RobotState, depth=1000)
    markers = peer.reader("/vsr/markers", MarkerArray, depth=1000)
    got = {"robot_state": [], "markers": []}
    end = time.monotonic() + secs
    last = None
    with open(out + ".ready", "w") as f:
        f.write("1")
    while time.monotonic() < end:
        n = 0
        for s in robot.take(N=500):
            if valid(s):
                got["robot_state"].append([time.time_ns()] + robot_key(s.header.stamp.sec, s.header.stamp.nanosec, s.sim_time))
                n += 1
        for s in markers.take(N=500):
            if valid(s):
                got["markers"].append(marker_key(s.markers))
                n += 1
        now = time.monotonic()
        if n:
            last = now
        elif last is not None and now - last > idle:
            break
        time.sleep(0.005)
    info(f"listener got {len(got['robot_state'])} robot_state, {len(got['markers'])} markers")
    with open(out, "w") as f:
        json.dump(got, f)


def bag_messages(bag):
    """(topic, log_time, decoded) of every non-event message, with rosbags AnyReader."""
    from pathlib import Path
    from rosbags.highlevel import AnyReader
    res = []
    with AnyReader([Path(bag)]) as ar:
        conns = [c for c in ar.connections if not c.topic.endswith("/_service_event")]
        for conn, t, raw in ar.messages(connections=conns):
            res.append((conn.topic, t, ar.deserialize(raw, conn.msgtype)))
    return res


def mode_replay(bag, out):
    from rospeer import check, finish
    got = json.load(open(out))
    msgs = bag_messages(bag)
    want_r = [robot_key(m.header.stamp.sec, m.header.stamp.nanosec, m.sim_time) for tp, _, m in msgs if tp == "/vsr/robot_state"]
    want_m = [marker_key(m.markers) for tp, _, m in msgs if tp == "/vsr/markers"]
    got_r = [x[1:] for x in got["robot_state"]]
    check("bag-has-robot-state", len(want_r) >= 20, f"{len(want_r)} robot_state, {len(want_m)} markers in the bag")
    check("replay-robot-state-same-order", got_r == want_r,
          f"received {len(got_r)}, recorded {len(want_r)}" + (
              "" if got_r == want_r else f"; first difference at {next((i for i, (a, b) in enumerate(zip(got_r, want_r)) if a != b), min(len(got_r), len(want_r)))}"))
    rec_t = [t for tp, t, _ in msgs if tp == "/vsr/robot_state"]
    got_t = [x[0] for x in got["robot_state"]]
    if len(rec_t) > 1 and len(got_t) > 1:
        ratio = (got_t[-1] - got_t[0]) / max(1, rec_t[-1] - rec_t[0])
        check("replay-timing", abs(ratio - 1) < 0.25,
              f"replayed span / recorded span = {ratio:.3f} (rate 1)")
    check("replay-markers-same-order", got["markers"] == want_m, f"received {len(got['markers'])}, recorded {len(want_m)}")
    finish()


def mode_kill(bag, out, kill_ns):
    from rospeer import check, finish
    got = json.load(open(out))
    msgs = bag_messages(bag)
    check("recovered-bag-decodes", len(msgs) > 0, f"{len(msgs)} messages decoded with AnyReader")
    in_bag = {tuple(robot_key(m.header.stamp.sec, m.header.stamp.nanosec, m.sim_time)) for tp, _, m in msgs if tp == "/vsr/robot_state"}
    before = [x for x in got["robot_state"] if x[0] < kill_ns - 1_000_000_000]
    missing = [x for x in before if tuple(x[1:]) not in in_bag]
    check("listener-saw-enough", len(before) >= 50, f"{len(before)} robot_state received more than 1 s before the kill")
    check("at-most-last-second-lost", not missing,
          f"{len(missing)} of {len(before)} messages older than 1 s missing" + (f", e.g. {missing[:3]}" if missing else ""))
    last = max(t for _, t, _ in msgs)
    check("last-message-within-1s-of-kill", last >= kill_ns - 1_000_000_000,
          f"last log time {(kill_ns - last) / 1e9:.3f} s before the kill")
    finish()


def mode_terrain(ready, go, secs):
    from rospeer import Peer, check, finish, wait_matched
    from vsr_types import TerrainReport
    peer = Peer(int(os.environ["ROS_DOMAIN_ID"]))
    end = time.monotonic() + secs
    latched = peer.writer("/vsr/terrain", TerrainReport, transient_local=True, depth=1)
    latched.write(TerrainReport(terrain="spiky"))
    with open(ready, "w") as f:
        f.write("1")
    while not os.path.exists(go) and time.monotonic() < end:
        time.sleep(0.05)
    check("terrain-go", os.path.exists(go), "the runner said go")
    vol = peer.writer("/vsr/terrain", TerrainReport)
    matched = 0
    while time.monotonic() < end:
        matched = vol.get_publication_matched_status().current_count
        if matched >= 2:
            break
        time.sleep(0.05)
    check("terrain-volatile-matched", matched >= 2, f"volatile writer matched {matched} readers")
    time.sleep(0.5)
    vol.write(TerrainReport(terrain="valley"))
    time.sleep(1.0)
    check("terrain-published", wait_matched(latched, 1, "latched writer"), "latched spiky, volatile valley")
    finish()


if __name__ == "__main__":
    m = sys.argv[1]
    if m == "calls":
        mode_calls(int(sys.argv[2]))
    elif m == "listen":
        mode_listen(sys.argv[2], float(sys.argv[3]), float(sys.argv[4]) if len(sys.argv) > 4 else 3.0)
    elif m == "replay":
        mode_replay(sys.argv[2], sys.argv[3])
    elif m == "kill":
        mode_kill(sys.argv[2], sys.argv[3], int(sys.argv[4]))
    elif m == "terrain":
        mode_terrain(sys.argv[2], sys.argv[3], float(sys.argv[4]))
    else:
        sys.exit(f"unknown mode {m}")
