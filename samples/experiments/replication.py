#!/usr/bin/env python3
"""The tables of EXPERIMENTS.md, row by row beside the seed's: reads the outputs of the commands
in samples/sweeps/seed-replication.toml and prints Markdown.

Usage: python3 samples/experiments/replication.py RUNS CMP   (pip install mcap, for Table III)
"""
import csv
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

# The seed's values (Morales 2007), by table.
TABLE_III = {"1.50": 156, "1.75": 71, "2.50": 53, "3.50": 11}
TABLE_VI = {"basic-prm": (10, 20), "obprm": (40, 80), "gauss-prm": (35, 220), "maprm": (25, 70),
            "bridge-test": (60, 180)}
TABLE_VII = {"rpp": (25, 30), "est": (10, 15), "rrt-expand": (10, 20), "rrt-connect": (10, 15)}
TABLE_VIII = {"basic-prm": (30, 80), "obprm": (55, 150), "gauss-prm": (30, 140), "maprm": (200, 240),
              "bridge-test": (80, 210)}
TABLE_IX = {"rpp": (15, 189), "est": (10, 40), "rrt-expand": (25, 166), "rrt-connect": (20, 108)}
TABLE_X = {("rigid-walls", "rrt-expand"): 1000, ("rigid-walls", "est"): 1400,
           ("rigid-walls", "rrt-connect"): 500, ("rigid-walls", "rpp"): 2300,
           ("rigid-maze", "rrt-expand"): 5800, ("rigid-maze", "est"): None,
           ("rigid-maze", "rrt-connect"): 700, ("rigid-maze", "rpp"): 1800}
DECAY = {
    "rigid-maze": {"basic-prm": (610, 226, 624, 0), "obprm": (1955, 648, 700, 100),
                   "maprm": (810, 600, 610, 100), "gauss-prm": (1300, 612, 631, 100),
                   "bridge-test": (3000, 1155, 1774, 100)},
    "rigid-hook": {"basic-prm": (2558, 57, 158, 0), "obprm": (1998, 144, 147, 100),
                   "maprm": (2100, 85, 263, 0), "gauss-prm": (2963, 177, 250, 60),
                   "bridge-test": (2048, 169, 200, 100)},
    "serial-hook-5": {"basic-prm": (1430, 324, 550, 30), "obprm": (1750, 471, 578, 80),
                      "maprm": (1478, 478, 591, 60), "gauss-prm": (1473, 356, 545, 30),
                      "bridge-test": (1600, 529, 711, 60)},
}
TABLE_I = {"rpp": (97, 31, 13, 53), "rrt-connect": (83, 12, 11, 60)}
ORDER = ["basic-prm", "obprm", "gauss-prm", "maprm", "bridge-test", "rpp", "est", "rrt-expand",
         "rrt-connect"]


def rows(path):
    if not os.path.exists(path):
        return {}
    return {r["planner"]: r for r in csv.DictReader(open(path))}


def num(x, digits=0):
    if x in (None, ""):
        return "-"
    return f"{float(x):.{digits}f}"


def table_iii(runs):
    out = ["| window width | seed: nodes to model passage (1 run) | ours: median (range) of 10 runs | order |",
           "|---|---|---|---|"]
    seen = {w: [] for w in TABLE_III}
    for s in range(10):
        log = os.path.join(runs, f"rigid-windows__basic-prm__s{s:02d}.mcap")
        text = subprocess.run([sys.executable, os.path.join(HERE, "windows.py"), log],
                              capture_output=True, text=True, check=True).stdout
        for line in text.splitlines()[2:]:
            w, n = [x.strip() for x in line.split("|")]
            seen[w].append(float("inf") if n == "never" else int(n))
    med = {w: statistics.median(v) for w, v in seen.items()}
    rank = sorted(med, key=med.get)
    for w in ["1.50", "1.75", "2.50", "3.50"]:
        v = seen[w]
        never = sum(x == float("inf") for x in v)
        finite = [x for x in v if x != float("inf")]
        rng = f"{min(finite)}-{max(finite)}" + (f", {never} never in 300" if never else "")
        out.append(f"| {w} | {TABLE_III[w]} | {med[w]:g} ({rng}) | {rank.index(w) + 1} of 4 (seed: "
                   f"{sorted(TABLE_III, key=TABLE_III.get).index(w) + 1}) |")
    return "\n".join(out)


def std_table(path, seed, node_cols, name):
    r = rows(path)
    out = [f"| planner | seed < 0.10 | seed < 0.05 | ours < 0.10 | ours < 0.05 |", "|---|---|---|---|---|"]
    for p in ORDER:
        if p in seed and p in r:
            a, b = node_cols
            out.append(f"| {p} | {seed[p][0]} | {seed[p][1]} | {r[p][a]} | {r[p][b]} |")
    return "\n".join(out)


def table_x(cmp):
    out = ["| problem | planner | seed: samples | ours: runs reaching | ours: samples (mean) | ours: nodes (mean) | ours / seed |",
           "|---|---|---|---|---|---|---|"]
    # EST with its density counted in the workspace (`density = 1`) is a row of its own.
    est_workspace = rows(os.path.join(cmp, "walls-est-workspace", "goal_region.csv"))
    for prob, folder in [("rigid-walls", "walls-trees"), ("rigid-maze", "maze-trees")]:
        r = rows(os.path.join(cmp, folder, "goal_region.csv"))
        if prob == "rigid-walls" and "est" in est_workspace:
            r["est (density 1)"] = est_workspace["est"]
        for p in ["rrt-expand", "est", "est (density 1)", "rrt-connect", "rpp"]:
            seed = TABLE_X.get((prob, p.split(" ")[0]))
            if p not in r:
                continue
            x = r[p]
            # RPP and EST log no samples of their own: their nodes are what they drew.
            no_samples = p.startswith("rpp") or p.startswith("est")
            ours = x["nodes_mean"] if no_samples else x["samples_mean"]
            reached = int(x["reached"])
            verdict = ("-" if seed is None or not reached else f"{float(ours) / seed:.2f}")
            if seed is None:
                verdict = "agrees (fails)" if reached == 0 else "differs (seed: failed)"
            samples = num(x["samples_mean"]) if reached else "-"
            if no_samples:
                samples = f"({p.split(' ')[0].upper()} logs no samples)"
            nodes = num(x["nodes_mean"]) if reached else "-"
            out.append(f"| {prob} | {p} | {seed or 'failed'} | {reached}/{x['runs']} | {samples} | {nodes} | {verdict} |")
    return "\n".join(out)


def ranks(xs):
    """Ranks from 1, ties sharing their mean rank."""
    order = sorted(range(len(xs)), key=lambda i: xs[i])
    out = [0.0] * len(xs)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and xs[order[j + 1]] == xs[order[i]]:
            j += 1
        for t in range(i, j + 1):
            out[order[t]] = (i + j) / 2 + 1
        i = j + 1
    return out


def spearman(a, b):
    """Spearman's rank correlation of two equally long lists (None under 3 items or no spread)."""
    if len(a) < 3:
        return None
    ra, rb = ranks(a), ranks(b)
    ma, mb = statistics.mean(ra), statistics.mean(rb)
    num_ = sum((x - ma) * (y - mb) for x, y in zip(ra, rb))
    den = (sum((x - ma) ** 2 for x in ra) * sum((y - mb) ** 2 for y in rb)) ** 0.5
    return num_ / den if den else None


def chance(a, b):
    """Share of the orderings of `a` that correlate with `b` at least as well as `a` does: the
    exact permutation p-value, what a random order of the planners would score."""
    import itertools
    rho = spearman(a, b)
    if rho is None:
        return None
    perms = list(itertools.permutations(a))
    return sum(1 for p in perms if (spearman(list(p), b) or -2) >= rho - 1e-12) / len(perms)


def order_line(label, ours, seed):
    """The planners' order against the text's, with its chance level."""
    keys = [p for p in ORDER if p in ours and ours[p] is not None and p in seed]
    a, b = [ours[p] for p in keys], [seed[p] for p in keys]
    rho, p = spearman(a, b), chance(a, b)
    if rho is None:
        return f"- {label}: too few planners reach it to rank"
    return f"- {label}: Spearman rho {rho:+.2f} over {len(keys)} planners (a random order does as well {100 * p:.0f} % of the time)"


def decay(cmp, prob, folder):
    """Table XI, XII or XIII: `folder` at the text's n = 20, k = 4 (the defaults), `folder`-50 at
    n = 50, k = 8 (samples/seed-decay.toml), then the planners' order against the text's."""
    r = rows(os.path.join(cmp, folder, "learning_decay.csv"))
    large = rows(os.path.join(cmp, folder + "-50", "learning_decay.csv"))
    out = ["| planner | seed nodes | ours nodes, n = 20, k = 4 (runs reaching) | ours, n = 50, k = 8 | seed max / sum | ours max / sum (steps) | seed witness % | ours witness % | ours components (largest's share) | ours checks |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for p in ORDER:
        if p not in DECAY[prob] or p not in r:
            continue
        n, mx, sm, w = DECAY[prob][p]
        x = r[p]
        big = "-"
        if p in large:
            reached = int(large[p]["reached"])
            big = f"{num(large[p]['nodes_mean']) if reached else '-'} ({reached}/{large[p]['runs']})"
        share = f"{100 * float(x['largest_share_mean']):.0f} %" if x.get("largest_share_mean") else "-"
        out.append(f"| {p} | {n} | {num(x['nodes_mean'])} ({x['reached']}/{x['runs']}) | {big} | {mx} / {sm} | "
                   f"{num(x['max_diameter_mean'])} / {num(x['sum_diameter_mean'])} | {w} | {num(x['queries_solved_percent_mean'])} | "
                   f"{num(x.get('components_mean'), 1)} ({share}) | {num(x.get('checks_mean'))} |")
    val = lambda d, col: {p: (float(d[p][col]) if d[p][col] and int(d[p]["reached"]) else None) for p in d}
    seed = lambda i: {p: v[i] for p, v in DECAY[prob].items()}
    out.append("")
    out.append(order_line("nodes at decay, n = 20, k = 4", val(r, "nodes_mean"), seed(0)))
    out.append(order_line("nodes at decay, n = 50, k = 8", val(large, "nodes_mean"), seed(0)))
    out.append(order_line("max-diameter at decay, n = 20, k = 4", val(r, "max_diameter_mean"), seed(1)))
    out.append(order_line("witness queries solved, n = 20, k = 4", val(r, "queries_solved_percent_mean"), seed(3)))
    return "\n".join(out)


# What the seed says of each planner's node types at the start of learning decay (VIII.D).
FIG_44_46 = {
    "rigid-maze, rigid-hook": {"basic-prm": "mostly cc-oversample", "obprm": "many cc-expand",
                               "maprm": "many more cc-expand than Basic-PRM",
                               "gauss-prm": "medium", "bridge-test": "many cc-expand"},
    "serial-hook-5": {"basic-prm": "surprisingly many cc-expand", "obprm": "many cc-expand",
                      "maprm": "many cc-expand", "gauss-prm": "the largest cc-expand share",
                      "bridge-test": "the fewest cc-expand"},
}


def figs_44_46(cmp):
    """cc-expand / cc-oversample shares at the start of learning decay, beside the seed's words."""
    d = {prob: rows(os.path.join(cmp, folder, "learning_decay.csv"))
         for prob, folder in [("rigid-maze", "maze-decay"), ("rigid-hook", "hook"),
                              ("serial-hook-5", "serial-hook")]}
    out = ["| planner | the seed (rigid-maze, rigid-hook) | rigid-maze | rigid-hook | the seed (serial-hook-5) | serial-hook-5 |",
           "|---|---|---|---|---|---|"]
    share = lambda prob, p: (f"{100 * float(d[prob][p]['cc_expand']):.0f} / {100 * float(d[prob][p]['cc_oversample']):.0f}"
                             if p in d[prob] else "-")
    for p in ORDER[:5]:
        out.append(f"| {p} | {FIG_44_46['rigid-maze, rigid-hook'][p]} | {share('rigid-maze', p)} | "
                   f"{share('rigid-hook', p)} | {FIG_44_46['serial-hook-5'][p]} | {share('serial-hook-5', p)} |")
    return "\n".join(out)


def table_i(cmp):
    out = ["| planner | seed: growth sites | ours | seed low / mid / high (of all nodes) | ours, of all nodes | ours, of growth sites |",
           "|---|---|---|---|---|---|"]
    d = os.path.join(cmp, "table-i")
    for p in ["rpp", "rrt-connect"]:
        v = []
        for run in sorted(os.listdir(d)) if os.path.isdir(d) else []:
            if f"__{p}__" in run:
                v.append(json.load(open(os.path.join(d, run, "summary.json")))["visibility"])
        if not v:
            continue
        m = lambda f: 100 * statistics.mean(f(x) for x in v)
        s = TABLE_I[p]
        out.append(f"| {p} | {s[0]} % | {m(lambda x: x['growth_site_fraction']):.0f} % | {s[1]} / {s[2]} / {s[3]} | "
                   f"{m(lambda x: x['of_nodes']['low']):.0f} / {m(lambda x: x['of_nodes']['mid']):.0f} / {m(lambda x: x['of_nodes']['high']):.0f} | "
                   f"{m(lambda x: x['low']):.0f} / {m(lambda x: x['mid']):.0f} / {m(lambda x: x['high']):.0f} |")
    return "\n".join(out)


def main(runs, cmp):
    print("### Table III\n" + table_iii(runs) + "\n")
    print("### Table VI\n" + std_table(os.path.join(cmp, "maze-prm", "std_thresholds.csv"), TABLE_VI,
                                          ("node_types_std_below_0.10", "node_types_std_below_0.05"), "VI") + "\n")
    print("### Table VII\n" + std_table(os.path.join(cmp, "walls-trees", "std_thresholds.csv"), TABLE_VII,
                                           ("node_types_std_below_0.10", "node_types_std_below_0.05"), "VII") + "\n")
    print("### Table VIII\n" + std_table(os.path.join(cmp, "maze-prm", "std_thresholds.csv"), TABLE_VIII,
                                            ("regions_std_below_0.10", "regions_std_below_0.05"), "VIII") + "\n")
    print("### Table IX\n" + std_table(os.path.join(cmp, "walls-trees", "std_thresholds.csv"), TABLE_IX,
                                          ("regions_std_below_0.10", "regions_std_below_0.05"), "IX") + "\n")
    print("### Table X\n" + table_x(cmp) + "\n")
    for t, prob, folder in [("XI", "rigid-maze", "maze-decay"), ("XII", "rigid-hook", "hook"),
                            ("XIII", "serial-hook-5", "serial-hook")]:
        print(f"### Table {t}\n" + decay(cmp, prob, folder) + "\n")
    print("### Figs 44-46 (cc-expand / cc-oversample %)\n" + figs_44_46(cmp) + "\n")
    print("### Table I\n" + table_i(cmp) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
