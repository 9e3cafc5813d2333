"""Benchmarks over DDS (see run_bench.sh): a batch through one and through two sim nodes,
get_gait latency for a stored terrain, and an on-demand transfer to a new terrain."""

import os
import random
import statistics
import time

from rospeer import Peer, check, finish, info
from vsr_types import (EvaluateRep, EvaluateReq, Gait, GetGaitRep, GetGaitReq, OptimiseRep,
                       OptimiseReq)

EP = float(os.environ.get("VSR_EPISODE_S", "5.0"))
N = int(os.environ.get("VSR_BENCH_BATCH", "40"))


def gaits(n, seed):
    rnd = random.Random(seed)
    return [Gait(genes=[rnd.random() for _ in range(5)]) for _ in range(n)]


def concurrent(calls):
    """Sends every (client, fields) request at once and waits for all replies."""
    t0 = time.monotonic()
    pending = []
    for cl, fields in calls:
        cl.seq += 1
        cl.writer.write(cl.req_type(client_guid=cl.guid, seq=cl.seq, **fields))
        pending.append(cl)
    replies = [None] * len(pending)
    end = t0 + 120
    while time.monotonic() < end and any(r is None for r in replies):
        for i, cl in enumerate(pending):
            if replies[i] is None:
                for s in cl.reader.take(N=4):
                    if s is not None and s.client_guid == cl.guid:
                        replies[i] = s
        time.sleep(0.0002)
    return replies, time.monotonic() - t0


def main():
    peer = Peer(int(os.environ["ROS_DOMAIN_ID"]))
    e1 = peer.client("/vsr/sim_1/evaluate", EvaluateReq, EvaluateRep)
    e2 = peer.client("/vsr/sim_2/evaluate", EvaluateReq, EvaluateRep)
    opt = peer.client("/vsr/optimiser/optimise", OptimiseReq, OptimiseRep)
    gg = peer.client("/vsr/repertoire/get_gait", GetGaitReq, GetGaitRep)
    for cl in (e1, e2, opt, gg):
        check(f"match {cl.service}", cl.wait_for_service(30), "")
    batch = gaits(N, 1)
    one, two = [], []
    for _ in range(3):
        r, dt = concurrent([(e1, dict(terrain="flat", duration=EP, gaits=batch))])
        check("one-node", r[0] is not None and r[0].ok and len(r[0].results) == N, f"{dt:.3f} s")
        one.append(dt)
        h = N // 2
        r, dt = concurrent([(e1, dict(terrain="flat", duration=EP, gaits=batch[:h])),
                            (e2, dict(terrain="flat", duration=EP, gaits=batch[h:]))])
        check("two-nodes", all(x is not None and x.ok for x in r), f"{dt:.3f} s")
        two.append(dt)
    info(f"BENCH evaluate {N} gaits x {EP} s: one sim node median {statistics.median(one):.3f} s, "
         f"two sim nodes median {statistics.median(two):.3f} s")
    ro, dto = opt.call(timeout_s=120, algorithm="map-elites", terrain="flat", budget=100, batch_size=20,
                       seed=1, wait=True)
    check("optimise", ro is not None and ro.ok, f"{ro.summary.elites if ro else 0} elites in {dto:.2f} s")
    info(f"BENCH optimise map-elites budget 100 batch 20 over 2 sim nodes: {dto:.2f} s")
    lat = []
    for _ in range(500):
        r, d = gg.call(terrain="flat", timeout_s=5)
        if r is not None and r.ok:
            lat.append(d * 1e3)
    lat.sort()
    check("latency", len(lat) == 500, "")
    info(f"BENCH get_gait(flat) n={len(lat)} p50={lat[len(lat) // 2]:.2f} ms "
         f"p99={lat[int(len(lat) * 0.99)]:.2f} ms max={lat[-1]:.2f} ms")
    for terrain in ("valley", "longspikes"):
        r, d = gg.call(terrain=terrain, timeout_s=120)
        check(f"transfer-{terrain}", r is not None and r.ok and r.source == "transfer", r.message if r else "")
        r2, d2 = gg.call(terrain=terrain, timeout_s=10)
        info(f"BENCH transfer to {terrain}: {ro.summary.elites} elites x {EP} s in {d * 1e3:.0f} ms, "
             f"then cached {d2 * 1e3:.1f} ms")
    finish()


if __name__ == "__main__":
    main()
