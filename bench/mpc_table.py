#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The closed-loop table of docs/mpc.md: `flinq mpc` on every bundled game, each solver, both
horizon modes, no noise, replanning every step. Run from the repository root after building:
python3 bench/mpc_table.py [extra flinq mpc options]. Writes its JSON files to /tmp."""
import json, os, subprocess, sys, statistics
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
from certificate_table import measured_at  # noqa: E402
args = sys.argv[1:]
print(f"Measured at commit {measured_at()} by `python3 bench/mpc_table.py`.")
print()
print("| game | solver | horizon | replans | iterations mean / max | latency p50 / p99 / max (ms) | max distance from open loop (m) | min distance (m) |")
print("|---|---|---|---|---|---|---|---|")
for g in ["intersection","overtaking","roundabout","two_unicycles"]:
  for s in ["baseline","flat"]:
    for h in ["shrinking","receding"]:
      out=f"/tmp/mpc_{g}_{s}_{h}.json"
      subprocess.run(["./build/flinq","mpc",g,"--solver",s,"--horizon",h,"-o",out]+args,stdout=subprocess.DEVNULL,check=False)
      d=json.load(open(out)); sm=d["summary"]; r=d["runs"][0]["replans"][1:]
      its=[x["iterations"] for x in r]
      L=sm["latency_ms"]
      print(f"| {g} | {s} | {h} | {sm['replans']} | {statistics.mean(its):.1f} / {max(its)} | {L['p50']:.1f} / {L['p99']:.1f} / {L['max']:.1f} | {sm['max_open_loop_deviation_m']:.3f} | {sm['minimum_distance_m']:.2f} |")
