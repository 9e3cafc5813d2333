"""Cyclone DDS peer (rmw_cyclonedds conventions) against the three vsr nodes (see run_suite.sh).

Phase `main`: discovery, bad requests then good ones, evaluate on two sim nodes (same results),
optimise (progress topic), get_gait from the archive and by transfer (checked against our own
evaluation of every elite), cache, latency, robot state and markers, terrain report -> /vsr/gait.
Phase `restart`: after the repertoire was killed and restarted, the archive is still served.
"""

import json
import math
import os
import sys
import time

from rospeer import Header, Peer, check, finish, info, take_for, wait_matched
from vsr_types import (
    EvaluateRep, EvaluateReq, Gait, GetArchiveRep, GetArchiveReq, GetGaitRep, GetGaitReq,
    GetParametersRep, GetParametersReq, ListArchivesRep, ListArchivesReq, MarkerArray,
    OptimisationProgress, OptimiseRep, OptimiseReq, RobotState, RunGaitRep, RunGaitReq,
    StoreArchiveRep, StoreArchiveReq, TerrainReport,
)

EPISODE = float(os.environ.get("VSR_EPISODE_S", "2.0"))
STATE = os.environ["VSR_SUITE_STATE"]  # JSON file shared between the phases
GOOD = [0.87, 0.77, 0.18, 0.10, 0.41]


def gait(genes):
    return Gait(genes=list(genes))


def archive_json(genomes, genome_len=5):
    """optim's GridArchive JSON on the preset's 10x10 squish x wobble grid, each genome an elite at
    (squish 0.3 m^2, wobble 0.01 rad^2), i.e. in cell 20: give at most one genome."""
    return json.dumps({
        "format_version": 1, "shape": [10, 10], "bounds": [[0.0, 1.4], [0.0, 0.14]], "rule": "Qdpy",
        "reject_duplicates": False, "genome_len": genome_len,
        "elites": [{"genome": list(g), "fitness": 1.0, "descriptor": [0.3, 0.01], "cell": 20, "evaluation": 1}
                   for g in genomes],
    })


def store_req(aid, archive):
    return dict(id=aid, terrain="flat", algorithm="map-elites", seed=1, evaluations=1, episode_s=EPISODE,
                archive_json=archive)


def clients(peer):
    c = {
        "eval1": peer.client("/vsr/sim_1/evaluate", EvaluateReq, EvaluateRep),
        "eval2": peer.client("/vsr/sim_2/evaluate", EvaluateReq, EvaluateRep),
        "run": peer.client("/vsr/sim_1/run_gait", RunGaitReq, RunGaitRep),
        "opt": peer.client("/vsr/optimiser/optimise", OptimiseReq, OptimiseRep),
        "gg": peer.client("/vsr/repertoire/get_gait", GetGaitReq, GetGaitRep),
        "la": peer.client("/vsr/repertoire/list_archives", ListArchivesReq, ListArchivesRep),
        "ga": peer.client("/vsr/repertoire/get_archive", GetArchiveReq, GetArchiveRep),
        "sa": peer.client("/vsr/repertoire/store_archive", StoreArchiveReq, StoreArchiveRep),
    }
    for name, cl in c.items():
        if not cl.wait_for_service(20):
            check(f"match-{name}", False, cl.service)
    return c


def bad(name, cl, needle, **fields):
    rep, _ = cl.call(timeout_s=15, **fields)
    ok = rep is not None and not rep.ok and needle.lower() in rep.message.lower()
    check(f"bad-{name}", ok, repr(rep.message) if rep else "no reply")


def phase_main(peer):
    disc = peer.discovery_reader()
    progress = peer.reader("/vsr/optimisation_progress", OptimisationProgress)
    robot = peer.reader("/vsr/robot_state", RobotState)
    markers = peer.reader("/vsr/markers", MarkerArray)
    gait_sub = peer.reader("/vsr/gait", Gait, transient_local=True, depth=1)
    terrain_pub = peer.writer("/vsr/terrain", TerrainReport)

    want = {("/vsr", n) for n in ("sim_1", "sim_2", "optimiser", "repertoire")}
    nodes = set()
    end = time.monotonic() + 20
    while time.monotonic() < end and not want <= nodes:
        for s in disc.take(N=50):
            for n in s.node_entities_info_seq:
                nodes.add((n.node_namespace, n.node_name))
        time.sleep(0.05)
    check("discovery", want <= nodes, f"ros_discovery_info nodes={sorted(nodes)}")

    c = clients(peer)

    # A run of bad requests; every one answered ok=false with a message naming the problem.
    bad("evaluate-terrain", c["eval1"], "lava", terrain="lava", duration=EPISODE, gaits=[gait(GOOD)])
    bad("evaluate-nan", c["eval1"], "gene 1", terrain="flat", duration=EPISODE,
        gaits=[gait([0.5, math.nan, 0.5, 0.5, 0.5])])
    bad("evaluate-range", c["eval1"], "outside", terrain="flat", duration=EPISODE,
        gaits=[gait([0.5, 0.5, 0.5, 0.5, 3.0])])
    bad("evaluate-count", c["eval1"], "expected 5 genes", terrain="flat", duration=EPISODE, gaits=[gait([0.5])])
    bad("evaluate-empty", c["eval1"], "empty batch", terrain="flat", duration=EPISODE, gaits=[])
    bad("evaluate-duration", c["eval1"], "duration", terrain="flat", duration=1e9, gaits=[gait(GOOD)])
    bad("optimise-algorithm", c["opt"], "annealing", algorithm="annealing", terrain="flat", budget=10,
        batch_size=5, seed=1, wait=True)
    bad("optimise-zero-budget", c["opt"], "budget is 0", algorithm="map-elites", terrain="flat", budget=0,
        batch_size=5, seed=1, wait=True)
    bad("optimise-absurd-budget", c["opt"], "limit", algorithm="map-elites", terrain="flat",
        budget=4_000_000_000, batch_size=5, seed=1, wait=True)
    bad("optimise-terrain", c["opt"], "moon", algorithm="cma-es", terrain="moon", budget=10, batch_size=5,
        seed=1, wait=True)
    bad("get-gait-terrain", c["gg"], "mud", terrain="mud")
    # Archives no sim node could evaluate, or with nothing in them: refused, nothing stored (the
    # next check still finds the store empty, and list-archives below only the optimised one).
    bad("store-archive-genes", c["sa"], "gene 0 (amplitude) = 7 is outside [0, 1]",
        **store_req("bad-genes", archive_json([[7.0, 0.5, 0.5, 0.5, 0.5]])))
    bad("store-archive-count", c["sa"], "expected 5 genes",
        **store_req("bad-count", archive_json([[0.5]], genome_len=None)))
    bad("store-archive-empty", c["sa"], "no elites", **store_req("bad-empty", archive_json([])))
    bad("get-gait-empty-store", c["gg"], "no archive", terrain="flat")
    bad("get-archive-id", c["ga"], "nope", id="nope")
    bad("run-gait-rate", c["run"], "rate", terrain="flat", gait=gait(GOOD), rate=-3.0)

    # Evaluate: the same batch on both sim nodes gives the same numbers.
    batch = [gait(GOOD), gait([0.3, 0.6, 0.0, 0.5, 1.0]), gait([0.1, 0.9, 0.25, 0.5, 0.75])]
    r1, dt1 = c["eval1"].call(terrain="flat", duration=EPISODE, gaits=batch)
    r2, _ = c["eval2"].call(terrain="flat", duration=EPISODE, gaits=batch)
    f1 = [e.fitness for e in r1.results] if r1 and r1.ok else None
    f2 = [e.fitness for e in r2.results] if r2 and r2.ok else None
    check("evaluate", f1 is not None and len(f1) == 3 and all(math.isfinite(x) for x in f1),
          f"sim_1 fitness={f1} in {dt1 * 1e3:.0f} ms ({r1.message if r1 else 'no reply'})")
    check("evaluate-same-on-two-nodes", f1 is not None and f1 == f2, f"sim_2 fitness={f2}")

    # Optimise (waits until done and stored), with progress on the topic.
    t0 = time.monotonic()
    ro, dto = c["opt"].call(timeout_s=45, algorithm="map-elites", terrain="flat", budget=40, batch_size=10,
                            seed=3, wait=True)
    check("optimise", ro is not None and ro.ok and ro.summary.evaluations == 40 and ro.summary.elites > 0,
          f"{ro.message!r} job={ro.job_id} elites={ro.summary.elites} best={ro.summary.best_fitness:.5f} "
          f"in {dto:.1f} s" if ro else "no reply")
    if ro is None or not ro.ok:
        finish()
    prog = take_for(progress, 3, want=100)
    done = [p for p in prog if p.job_id == ro.job_id and p.done]
    check("progress", len(prog) >= 2 and len(done) == 1 and done[0].evaluations == 40,
          f"{len(prog)} progress messages, final evaluations={done[0].evaluations if done else None}")

    rl, _ = c["la"].call()
    ids = [a.id for a in rl.archives] if rl else []
    check("list-archives", rl is not None and rl.ok and ids == [ro.job_id], f"ids={ids}")

    rf, _ = c["gg"].call(terrain="flat")
    check("get-gait-flat", rf is not None and rf.ok and rf.source == "archive" and rf.archive_id == ro.job_id
          and rf.elite.fitness == ro.summary.best_fitness,
          f"source={rf.source} fitness={rf.elite.fitness} genes={list(rf.elite.gait.genes)}" if rf else "no reply")

    ra, _ = c["ga"].call(id=ro.job_id)
    elites = list(ra.elites) if ra and ra.ok else []
    check("get-archive", len(elites) == ro.summary.elites and max(e.fitness for e in elites) == ro.summary.best_fitness,
          f"{len(elites)} elites")

    # Transfer: our own evaluation of every elite on spiky, through a sim node, must agree.
    t1 = time.monotonic()
    rs, dts = c["gg"].call(timeout_s=40, terrain="spiky")
    ours, _ = c["eval2"].call(timeout_s=40, terrain="spiky", duration=EPISODE,
                              gaits=[gait(e.gait.genes) for e in elites])
    our_best = max((e.fitness for e in ours.results if e.ok), default=None) if ours and ours.ok else None
    check("get-gait-transfer", rs is not None and rs.ok and rs.source == "transfer" and rs.elite.fitness == our_best,
          f"source={rs.source} fitness={rs.elite.fitness} ours={our_best} transfer took {dts * 1e3:.0f} ms"
          if rs else "no reply")
    rc, dtc = c["gg"].call(terrain="spiky")
    check("get-gait-cached", rc is not None and rc.ok and rc.source == "transfer-cached"
          and rc.elite.fitness == rs.elite.fitness, f"{rc.source if rc else None} in {dtc * 1e3:.1f} ms")

    # Latency of get_gait for a stored terrain.
    lat = []
    for _ in range(200):
        r, d = c["gg"].call(terrain="flat", timeout_s=5)
        if r is not None and r.ok:
            lat.append(d * 1e3)
    lat.sort()
    p50 = lat[len(lat) // 2] if lat else None
    p99 = lat[min(len(lat) - 1, int(len(lat) * 0.99))] if lat else None
    check("get-gait-latency", len(lat) == 200, f"n={len(lat)} p50={p50:.2f} ms p99={p99:.2f} ms" if lat else "")

    # Live robot.
    states = take_for(robot, 10, want=5)
    check("robot-state", len(states) >= 5 and all(len(s.voxels) > 0 for s in states)
          and states[-1].sim_time >= 0 and states[-1].header.frame_id == "world",
          f"{len(states)} states, voxels={len(states[-1].voxels) if states else 0}, "
          f"terrain={states[-1].terrain if states else None}")
    ms = take_for(markers, 10, want=2)
    check("markers", len(ms) >= 2 and len(ms[-1].markers) == 3 and len(ms[-1].markers[0].points) > 0,
          f"{len(ms)} MarkerArrays, ns={[m.ns for m in ms[-1].markers] if ms else None}")
    rr, _ = c["run"].call(terrain="", gait=gait(rf.elite.gait.genes), rate=2.0)
    check("run-gait", rr is not None and rr.ok, rr.message if rr else "no reply")

    # Terrain report -> the repertoire publishes the gait for it on /vsr/gait.
    wait_matched(terrain_pub, 10, "terrain writer")
    terrain_pub.write(TerrainReport(header=Header(), terrain="spiky"))
    g = take_for(gait_sub, 15, want=1, pred=lambda s: list(s.genes) == list(rs.elite.gait.genes))
    check("terrain-report-gait", len(g) == 1, f"/vsr/gait genes={list(g[0].genes) if g else None}")

    # Several optimisations queued: two answered at once (wait=false), a third waits; FIFO order
    # means all three are stored when the third answers. Covers CMA-ES and CMA-ME too.
    q1, dq1 = c["opt"].call(algorithm="cma-es", terrain="flat", budget=20, batch_size=10, seed=4, wait=False)
    q2, dq2 = c["opt"].call(algorithm="cma-me", terrain="spiky", budget=20, batch_size=10, seed=5, wait=False)
    check("optimise-queued", q1 is not None and q1.ok and q2 is not None and q2.ok and q1.job_id != q2.job_id,
          f"{q1.message if q1 else None!r} in {dq1 * 1e3:.0f} ms, {q2.message if q2 else None!r}")
    q3, _ = c["opt"].call(timeout_s=45, algorithm="map-elites", terrain="spiky", budget=20, batch_size=10,
                          seed=6, wait=True)
    rl, _ = c["la"].call()
    got = sorted((a.algorithm, a.terrain) for a in rl.archives) if rl else []
    check("optimise-queue-done", q3 is not None and q3.ok and len(got) == 4
          and got == sorted([("map-elites", "flat"), ("cma-es", "flat"), ("cma-me", "spiky"), ("map-elites", "spiky")]),
          f"archives={got}")

    # The same seed evaluated in-process (a second optimiser, in_process:=true) gives the same
    # archive as the run spread over two sim nodes.
    local = peer.client("/vsr/optimiser_local/optimise", OptimiseReq, OptimiseRep)
    local.wait_for_service(20)
    rloc, _ = local.call(timeout_s=45, algorithm="map-elites", terrain="flat", budget=40, batch_size=10,
                         seed=3, wait=True)
    ral, _ = c["ga"].call(id=rloc.job_id if rloc else "")
    same = (ral is not None and ral.ok
            and [(list(e.gait.genes), e.fitness, e.cell) for e in ral.elites]
            == [(list(e.gait.genes), e.fitness, e.cell) for e in elites])
    check("optimise-same-in-process", rloc is not None and rloc.ok and same,
          f"in-process job {rloc.job_id if rloc else None}: {len(ral.elites) if ral else 0} elites, "
          f"identical to the sim-node run: {same}")
    rl, _ = c["la"].call()
    rs2, _ = c["gg"].call(terrain="spiky")
    check("get-gait-spiky-archive", rs2 is not None and rs2.ok and rs2.source == "archive"
          and rs2.elite.fitness >= 0, f"source={rs2.source if rs2 else None} from {rs2.archive_id if rs2 else None}")
    rf2, _ = c["gg"].call(terrain="flat")

    # `ros2 param get` on rmw_cyclonedds_cpp: get_parameters in the Cyclone mapping, three times,
    # to sim_2. ros2-client serves parameters with the Enhanced mapping only, so there is no reply
    # (the README's stated limit); run_suite.sh checks that sim_2 logged it once, with a hint.
    pc = peer.client("/vsr/sim_2/get_parameters", GetParametersReq, GetParametersRep)
    matched = pc.wait_for_service(20)
    replies = [pc.call(timeout_s=2, names=["episode_s"])[0] for _ in range(3)] if matched else []
    check("param-cyclone-no-reply", matched and len(replies) == 3 and all(r is None for r in replies),
          f"matched={matched}, replies={replies}")

    with open(STATE, "w") as f:
        json.dump({"ids": sorted(a.id for a in rl.archives), "best": rf2.elite.fitness, "p50_ms": p50,
                   "p99_ms": p99, "transfer_ms": dts * 1e3, "optimise_s": dto}, f)
    info(f"figures get_gait p50={p50:.2f} ms p99={p99:.2f} ms transfer={dts * 1e3:.0f} ms optimise={dto:.1f} s")


def phase_restart(peer):
    st = json.load(open(STATE))
    c = {"gg": peer.client("/vsr/repertoire/get_gait", GetGaitReq, GetGaitRep),
         "la": peer.client("/vsr/repertoire/list_archives", ListArchivesReq, ListArchivesRep)}
    for cl in c.values():
        cl.wait_for_service(20)
    rl, _ = c["la"].call()
    ids = [a.id for a in rl.archives] if rl else []
    check("restart-list", sorted(ids) == st["ids"], f"ids={ids} ({rl.message if rl else 'no reply'})")
    rf, _ = c["gg"].call(terrain="flat")
    check("restart-get-gait", rf is not None and rf.ok and rf.source == "archive"
          and rf.elite.fitness == st["best"], f"fitness={rf.elite.fitness if rf else None} expected {st['best']}")


def main():
    peer = Peer(int(os.environ["ROS_DOMAIN_ID"]))
    {"main": phase_main, "restart": phase_restart}[sys.argv[1]](peer)
    finish()


if __name__ == "__main__":
    main()
