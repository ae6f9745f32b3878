#!/usr/bin/env python3
"""A PRM written in Python and recorded with planscope_log: every sample, every local-planner
call (failures included) and every witness query goes to the log, which `planscope analyze`
then reads like one of its own planners' logs.

The problem is planscope's bundled `planar-point` (a point of radius 0.05 among boxes); the
collision check and the straight-line local planner below are this file's own.

Usage: python3 python/examples/prm.py OUT.mcap [--nodes N] [--seed S] [--k K]
"""
import argparse
import heapq
import math
import random
import sys
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from planscope_log import Space, Writer  # noqa: E402

PROBLEM = Path(__file__).resolve().parents[2] / "problems" / "planar-point.toml"


class World:
    """The problem's boxes (x, y only) and the point robot's radius."""

    def __init__(self, spec):
        self.boxes = [(o["at"][0], o["at"][1], o["box"][0], o["box"][1])
                      for o in spec["obstacles"]]
        self.radius = spec["robot"]["links"][0]["shapes"][0]["sphere"]
        self.checks = 0

    def free(self, q):
        self.checks += 1
        for cx, cy, hx, hy in self.boxes:
            dx = max(abs(q[0] - cx) - hx, 0.0)
            dy = max(abs(q[1] - cy) - hy, 0.0)
            if dx * dx + dy * dy < self.radius * self.radius:
                return False
        return True

    def motion(self, a, b, resolution):
        """Straight line at the problem's resolution: (collision-free?, checks spent)."""
        before = self.checks
        steps = max(1, math.ceil(math.dist(a, b) / resolution))
        ok = all(self.free([a[0] + (b[0] - a[0]) * i / steps, a[1] + (b[1] - a[1]) * i / steps])
                 for i in range(1, steps + 1))
        return ok, self.checks - before


def shortest(adj, space, nodes, s, g):
    dist, prev, heap = {s: 0.0}, {}, [(0.0, s)]
    while heap:
        d, u = heapq.heappop(heap)
        if u == g:
            path = [g]
            while path[-1] != s:
                path.append(prev[path[-1]])
            return path[::-1], d
        if d > dist[u]:
            continue
        for v in adj[u]:
            nd = d + space.distance(nodes[u], nodes[v])
            if nd < dist.get(v, math.inf):
                dist[v], prev[v] = nd, u
                heapq.heappush(heap, (nd, v))
    return [], None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--nodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--k", type=int, default=8)
    a = ap.parse_args()
    spec = tomllib.loads(PROBLEM.read_text())
    space = Space.from_toml(PROBLEM)
    world = World(spec)
    res = spec["local_planner"]["resolution"]
    rng = random.Random(a.seed)
    nodes, adj = [], []
    with Writer(a.out, PROBLEM, space, "python-prm", {"k": a.k}, seed=a.seed) as log:
        while len(nodes) < a.nodes:
            it = log.iteration()
            q = [rng.uniform(lo, hi) for lo, hi in space.translation]
            valid = world.free(q)
            s = log.sample(q, valid, checks=1)
            if not valid:
                continue
            near = sorted(range(len(nodes)), key=lambda i: space.distance(q, nodes[i]))[: a.k]
            v = log.node(q, sample=s)
            nodes.append(q)
            adj.append(set())
            for u in near:
                ok, checks = world.motion(q, nodes[u], res)
                # Same component already: planscope's basic-prm tries it too, but does not add.
                log.edge(v, u, success=ok, added=ok, checks=checks,
                         length=space.distance(q, nodes[u]), iteration=it)
                if ok:
                    adj[v].add(u)
                    adj[u].add(v)
            if len(nodes) % 20 == 0:
                for qd in spec.get("queries", []) or [{"name": "start-goal",
                                                       "start": spec["start"],
                                                       "goal": spec["goal"]}]:
                    ends = []
                    for c in (qd["start"], qd["goal"]):
                        by = sorted(range(len(nodes)), key=lambda i: space.distance(c, nodes[i]))
                        ends.append(next((i for i in by[:a.k] if world.motion(c, nodes[i], res)[0]),
                                         None))
                    path, length = ([], None)
                    if None not in ends:
                        path, length = shortest(adj, space, nodes, *ends)
                    log.query(qd["name"], qd["start"], qd["goal"], path, length, iteration=it)
    print(f"{a.out}: {len(nodes)} nodes, {log.counts['edges']} local-planner calls "
          f"({log.counts['edges_added']} added), {log.counts['checks']} checks")


if __name__ == "__main__":
    main()
