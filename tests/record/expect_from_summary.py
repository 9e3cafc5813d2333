#!/usr/bin/env python3
"""Turns the recorder's JSON summary (last line of its stdout) into check_bag.py's EXPECT file.

Usage: expect_from_summary.py SUMMARY_OUT EXPECT_OUT [VERSION DISTRO]
"""
import json
import sys

lines = [l for l in open(sys.argv[1]).read().splitlines() if l.startswith("{")]
if not lines:
    sys.exit("FAIL recorder printed no summary")
s = json.loads(lines[-1])
exp = {"counts": s["topics"]}
if len(sys.argv) > 4:
    exp["version"] = int(sys.argv[3])
    exp["ros_distro"] = sys.argv[4]
json.dump(exp, open(sys.argv[2], "w"))
print("INFO recorder summary:", json.dumps(s))
