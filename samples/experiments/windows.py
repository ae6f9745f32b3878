#!/usr/bin/env python3
"""Table III of the seed: the node count at which the roadmap first gets an edge through each
window of rigid-windows, read straight from a planscope log with the Python `mcap` reader.

The wall is the plane z = 0 (one cube thick); an added edge whose endpoints lie on opposite
sides of it crosses at the x where its straight line meets z = 0, and that x names the window.

Usage: python3 samples/experiments/windows.py LOG.mcap   (pip install mcap protobuf)
"""
import sys
from pathlib import Path

from mcap.reader import make_reader

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
from planscope_log.messages import read_messages  # noqa: E402

# Window openings along x, left to right (problems/generate.py: square windows centred at
# x = -7.25, -3.875, -0.75, 3.25, 1.5, 1.75, 2.5 and 3.5 wide).
WINDOWS = [("1.50", -8.0, -6.5), ("1.75", -4.75, -3.0), ("2.50", -2.0, 0.5), ("3.50", 1.5, 5.0)]


def main(path):
    nodes = []
    first = {}
    with open(path, "rb") as f:
        for channel, _, m in read_messages(make_reader(f), topics=["/nodes", "/edges"]):
            if channel.topic == "/nodes":
                nodes.append(m["config"])
            elif channel.topic == "/edges":
                e = m
                if not e.get("added"):
                    continue
                a, b = nodes[e["from"]], nodes[e["to"]]
                if (a[2] < 0) == (b[2] < 0):
                    continue
                t = a[2] / (a[2] - b[2])
                x = a[0] + t * (b[0] - a[0])
                for name, lo, hi in WINDOWS:
                    if lo <= x <= hi and name not in first:
                        first[name] = len(nodes)
    print("window width | nodes to model passage")
    print("---|---")
    for name, _, _ in WINDOWS[::-1]:
        print(f"{name} | {first.get(name, 'never')}")


if __name__ == "__main__":
    main(sys.argv[1])
