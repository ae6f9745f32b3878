#!/usr/bin/env python3
"""How many rows of the seed's Tables XI-XIII our learning decay matches within a factor of two,
for every bin size n and window k the seed says it used ("bins that vary from 20 to 50 nodes",
"sliding windows that vary from 4 to 8 bins", VI.B).

It reads `planscope analyze --set bin_size=10` outputs (one folder per log, named like the
sweep's logs) and rebins their diameters: bin i of size n = 10 m ends where bin (i + 1) m - 1
of size 10 ends. Delta(i, k) is equation 6.1, and the stage is the first-fall rule at t_lw, both
written again here, from the text, as a check on the analyzer: the script also prints where its
crossing differs from a `compare` folder's learning_decay.csv at that folder's n and k.

Usage: python3 samples/experiments/decay_grid.py BINS10 [CMP_FOLDER N K ...]
"""
import csv
import functools
import os
import statistics
import sys

from replication import DECAY, ORDER, within2

T_LW = 0.02


@functools.lru_cache(maxsize=None)
def series(folder):
    """(nodes, max-diameter, sum-diameter) per bin, read once per folder for the whole grid."""
    with open(os.path.join(folder, "bins.csv")) as f:
        return [(int(r["nodes"]), float(r["max_diameter"]), float(r["sum_diameter"]))
                for r in csv.DictReader(f)]


def delta(s, i, k):
    """Equation 6.1 over the terms that exist; from 0 to non-zero counts as a change of 1."""
    total = 0.0
    for j in range(min(k, i)):
        now, before = s[i - j], s[i - j - 1]
        total += (0.0 if now == 0 else 1.0) if before == 0 else abs(now - before) / abs(before)
    return total


def crossing(rows, n, k):
    """Nodes at the start of the first bin i >= k where both rates are below t_lw (None: never)."""
    full = [r for r in rows if r[0] % n == 0]
    mx, sm = [r[1] for r in full], [r[2] for r in full]
    for i in range(k, len(full)):
        if delta(mx, i, k) < T_LW and delta(sm, i, k) < T_LW:
            return i * n
    return None


def runs(bins10, prob, planner):
    prefix = f"{prob}__{planner}__s"
    return sorted(os.path.join(bins10, d) for d in os.listdir(bins10) if d.startswith(prefix))


def means(bins10, n, k):
    """Per (problem, planner): mean crossing over the runs that reach it, and how many do."""
    out = {}
    for prob, table in DECAY.items():
        for p in ORDER:
            if p not in table:
                continue
            xs = [crossing(series(r), n, k) for r in runs(bins10, prob, p)]
            reached = [x for x in xs if x is not None]
            if xs:
                out[(prob, p)] = (statistics.mean(reached) if reached else None, len(reached), len(xs))
    return out


def matches(m):
    return sum(1 for (prob, p), (x, _, _) in m.items()
               if x is not None and within2(x, DECAY[prob][p][0]))


def main(bins10, checks):
    ns, ks = [20, 30, 40, 50], [4, 5, 6, 7, 8]
    print("| n \\ k | " + " | ".join(str(k) for k in ks) + " |")
    print("|---|" + "---|" * len(ks))
    for n in ns:
        cells = []
        for k in ks:
            m = means(bins10, n, k)
            cells.append(f"{matches(m)} / {len(m)}")
        print(f"| {n} | " + " | ".join(cells) + " |")
    for folder, n, k in checks:
        with open(os.path.join(folder, "learning_decay.csv")) as f:
            theirs = {r["planner"]: r for r in csv.DictReader(f)}
        for (prob, p), (x, reached, total) in means(bins10, n, k).items():
            r = theirs.get(p)
            if r is None or r["problem"] != prob:
                continue
            a = float(r["nodes_mean"]) if r["nodes_mean"] else None
            if (a is None) != (x is None) or (a is not None and abs(a - x) > 1e-6) \
                    or int(r["reached"]) != reached:
                print(f"differs: {folder} {prob} {p}: analyzer {a} ({r['reached']}), "
                      f"here {x} ({reached}/{total})")
                sys.exit(1)
        print(f"{folder}: equal to the analyzer at n = {n}, k = {k}")


if __name__ == "__main__":
    a = sys.argv[2:]
    main(sys.argv[1], [(a[i], int(a[i + 1]), int(a[i + 2])) for i in range(0, len(a), 3)])
