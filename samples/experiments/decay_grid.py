#!/usr/bin/env python3
"""Learning decay over every bin size n and window k the seed says it used ("bins that vary from
20 to 50 nodes", "sliding windows that vary from 4 to 8 bins", VI.B): per (n, k) the planners'
order against Tables XI-XIII (Spearman's rho, per problem), and per row how far its crossing moves
over the grid, which is what the text's claim of consistent results across those settings says
should be little.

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

from replication import DECAY, ORDER, spearman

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
    """The node at which the first-fall rule fires at t_lw: the end of the first bin i >= k
    where both rates are below it (None: never), as the analyzer reports a crossing."""
    full = [r for r in rows if r[0] % n == 0]
    mx, sm = [r[1] for r in full], [r[2] for r in full]
    for i in range(k, len(full)):
        if delta(mx, i, k) < T_LW and delta(sm, i, k) < T_LW:
            return (i + 1) * n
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


def rhos(m):
    """Per problem, Spearman's rho of the planners' mean crossings against the text's nodes."""
    out = {}
    for prob in DECAY:
        keys = [p for p in ORDER if (prob, p) in m and m[(prob, p)][0] is not None]
        out[prob] = spearman([m[(prob, p)][0] for p in keys], [DECAY[prob][p][0] for p in keys])
    return out


def main(bins10, checks):
    ns, ks = [20, 30, 40, 50], [4, 5, 6, 7, 8]
    grid = {(n, k): means(bins10, n, k) for n in ns for k in ks}
    fmt = lambda x: "-" if x is None else f"{x:+.2f}"
    print("Spearman rho of the planners' order (nodes at decay) with the text's, rigid-maze / rigid-hook / serial-hook-5:\n")
    print("| n \\ k | " + " | ".join(str(k) for k in ks) + " |")
    print("|---|" + "---|" * len(ks))
    for n in ns:
        cells = [" / ".join(fmt(v) for v in rhos(grid[(n, k)]).values()) for k in ks]
        print(f"| {n} | " + " | ".join(cells) + " |")
    print("\nEach row's mean crossing over the grid (min - max nodes, max / min) and at the text's n = 20, k = 4:\n")
    print("| problem | planner | text | n = 20, k = 4 | min - max over the grid | max / min | runs reaching (min - max) |")
    print("|---|---|---|---|---|---|---|")
    spreads = []
    for (prob, p) in grid[(20, 4)]:
        xs = [grid[c][(prob, p)][0] for c in grid if grid[c].get((prob, p)) and grid[c][(prob, p)][0] is not None]
        reach = [grid[c][(prob, p)][1] for c in grid if grid[c].get((prob, p))]
        at = grid[(20, 4)][(prob, p)][0]
        if xs:
            spreads.append(max(xs) / min(xs))
        print(f"| {prob} | {p} | {DECAY[prob][p][0]} | {'-' if at is None else f'{at:.0f}'} | "
              f"{f'{min(xs):.0f} - {max(xs):.0f}' if xs else '-'} | {f'{max(xs) / min(xs):.1f}' if xs else '-'} | "
              f"{min(reach)} - {max(reach)} |")
    if spreads:
        print(f"\nmedian max / min over the rows: {statistics.median(spreads):.1f}; largest {max(spreads):.1f}")
    for folder, n, k in checks:
        with open(os.path.join(folder, "learning_decay.csv")) as f:
            theirs = {r["planner"]: r for r in csv.DictReader(f)}
        for (prob, p), (x, reached, total) in means(bins10, n, k).items():
            r = theirs.get(p)
            if r is None or r["problem"] != prob:
                continue
            a = float(r["nodes_mean"]) if r["nodes_mean"] and int(r["reached"]) else None
            if (a is None) != (x is None) or (a is not None and abs(a - x) > 1e-6) \
                    or int(r["reached"]) != reached:
                print(f"differs: {folder} {prob} {p}: analyzer {a} ({r['reached']}), "
                      f"here {x} ({reached}/{total})")
                sys.exit(1)
        print(f"{folder}: equal to the analyzer at n = {n}, k = {k}")


if __name__ == "__main__":
    a = sys.argv[2:]
    main(sys.argv[1], [(a[i], int(a[i + 1]), int(a[i + 2])) for i in range(0, len(a), 3)])
