#!/usr/bin/env python3
"""EXPERIMENTS.md's "Metrics while planning" section: records the runs below (skipping logs
already there) and prints the section's tables as Markdown.

- IMG stop: Basic-PRM stopped at learning decay (`--stop-at`, at the defaults n = 20, k = 4 and
  at the seed's n = 50, k = 8 of `samples/seed-decay.toml`) against the same planner run to a
  fixed 2000 nodes, on rigid-maze, rigid-walls and OMPL.app's BugTrap_planar (a narrow passage).
- Switching: Basic-PRM switching to OBPRM or Gauss-PRM at learning decay against each planner
  alone, until the witness queries are solved (at most 2000 nodes).
- Region-adaptive: adaptive-prm against Basic-PRM and OBPRM, until solved (at most 4000 nodes).

Usage: python3 samples/experiments/img.py PLANSCOPE OMPL_RESOURCES RUNS
       (e.g. target/release/planscope ../shared/ompl-resources runs/img; needs `pip install mcap`)
"""
import json
import os
import statistics
import subprocess
import sys

from mcap.reader import make_reader

SEEDS = range(1, 9)
SEED_DECAY = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "seed-decay.toml")


def problems(ompl):
    return {
        "rigid-maze": "rigid-maze",
        "rigid-walls": "rigid-walls",
        "BugTrap_planar": os.path.join(ompl, "2D", "BugTrap_planar.cfg"),
    }


def runs(ompl):
    """(experiment, problem, configuration, seed, record arguments)."""
    p = problems(ompl)
    out = []
    for name in ["rigid-maze", "rigid-walls", "BugTrap_planar"]:
        for s in SEEDS:
            base = ["--problem", p[name], "--planner", "basic-prm", "--nodes", "2000", "--seed", str(s)]
            out.append(("stop", name, "fixed 2000", s, base))
            out.append(("stop", name, "IMG stop", s, base + ["--stop-at", "learning-decay"]))
            # The seed's own bin size and window (VI.B's largest), beside the defaults.
            out.append(("stop", name, "IMG stop n=50 k=8", s,
                        base + ["--stop-at", "learning-decay", "--config", SEED_DECAY]))
    for name in ["rigid-maze", "BugTrap_planar"]:
        for s in SEEDS:
            solve = ["--problem", p[name], "--nodes", "2000", "--until-solved", "--seed", str(s)]
            for planner in ["basic-prm", "obprm", "gauss-prm"]:
                out.append(("switch", name, planner, s, solve + ["--planner", planner]))
            for then in ["obprm", "gauss-prm"]:
                out.append(("switch", name, f"basic-prm>{then}", s,
                            solve + ["--planner", "basic-prm", "--switch-at", "learning-decay",
                                     "--then", then]))
    for name in ["rigid-walls", "BugTrap_planar"]:
        for s in SEEDS:
            solve = ["--problem", p[name], "--nodes", "4000", "--until-solved", "--seed", str(s)]
            for planner in ["basic-prm", "obprm", "adaptive-prm"]:
                out.append(("adaptive", name, planner, s, solve + ["--planner", planner]))
            out.append(("adaptive", name, "adaptive-prm d=10", s,
                        solve + ["--planner", "adaptive-prm", "--set", "d=10"]))
    return out


def log_path(root, exp, problem, config, seed):
    safe = config.replace(" ", "-").replace(">", "-then-").replace("=", "")
    return os.path.join(root, exp, f"{problem}-{safe}-{seed}.mcap")


def read(log):
    """What a table needs from one log, read with the official mcap reader."""
    r = {"phases": [], "hard": 0, "samples": 0}
    solved = {}
    with open(log, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            t = channel.topic
            if t == "/run/end":
                d = json.loads(message.data)
                c = d["counts"]
                r["nodes"], r["checks"] = c["nodes"], c["checks"]
                r["stop"] = d["stop_reason"]
                tm = d["time"]
                r["wall_s"] = tm["total_ns"] * 1e-9
                r["planner_s"] = (tm["sampling_ns"] + tm["connection_ns"] + tm["neighbour_ns"]) * 1e-9
            elif t == "/queries":
                d = json.loads(message.data)
                solved[d["name"]] = solved.get(d["name"], False) or d["solved"]
            elif t == "/run/phase":
                d = json.loads(message.data)
                r["phases"].append((d["planner"], d["nodes"]))
            elif t == "/samples":
                r["samples"] += 1
                # The purpose's text, in JSON (2.x) and protobuf (3.0) alike.
                if b"hard-region" in message.data:
                    r["hard"] += 1
    r["solved"] = bool(solved) and all(solved.values())
    return r


def med(xs, fmt="{:.0f}"):
    xs = [x for x in xs if x is not None]
    if not xs:
        return "-"
    return f"{fmt.format(statistics.median(xs))} ({fmt.format(min(xs))}-{fmt.format(max(xs))})"


def main():
    binary, ompl, root = sys.argv[1:4]
    results = {}
    for exp, problem, config, seed, args in runs(ompl):
        log = log_path(root, exp, problem, config, seed)
        if not os.path.exists(log):
            os.makedirs(os.path.dirname(log), exist_ok=True)
            subprocess.run([binary, "record", *args, "-o", log + ".part"], check=True,
                           stderr=subprocess.DEVNULL)
            os.rename(log + ".part", log)
        results.setdefault((exp, problem, config), []).append(read(log))

    print("### IMG: stopped at learning decay against fixed-size roadmaps (Basic-PRM, 8 seeds)\n")
    print("Medians (range) over seeds 1-8. `--stop-at learning-decay` caps at the fixed size, so a "
          "run that never reaches the stage has the fixed run's nodes. Wall time includes the "
          "live analysis; planner time is the run's sampling, connection and neighbour time.\n")
    print("| problem | roadmap | nodes | nodes saved | wall s | planner s | checks | runs with every query solved |")
    print("|---|---|---|---|---|---|---|---|")
    for problem in ["rigid-maze", "rigid-walls", "BugTrap_planar"]:
        fixed = results[("stop", problem, "fixed 2000")]
        for config in ["fixed 2000", "IMG stop", "IMG stop n=50 k=8"]:
            rs = results[("stop", problem, config)]
            saved = [100 * (1 - r["nodes"] / f["nodes"]) for r, f in zip(rs, fixed)]
            print(f"| {problem} | {config} | {med([r['nodes'] for r in rs])} | "
                  f"{med(saved, '{:.0f}') + ' %' if config != 'fixed 2000' else '-'} | "
                  f"{med([r['wall_s'] for r in rs], '{:.2f}')} | {med([r['planner_s'] for r in rs], '{:.2f}')} | "
                  f"{med([r['checks'] for r in rs])} | {sum(r['solved'] for r in rs)}/{len(rs)} |")

    print("\n### Switching at learning decay against single planners (until solved, at most 2000 nodes, 8 seeds)\n")
    print("| problem | planners | runs solved | nodes | checks | wall s | runs that switched | switch node |")
    print("|---|---|---|---|---|---|---|---|")
    for problem in ["rigid-maze", "BugTrap_planar"]:
        for config in ["basic-prm", "obprm", "gauss-prm", "basic-prm>obprm", "basic-prm>gauss-prm"]:
            rs = results[("switch", problem, config)]
            switched = [r for r in rs if len(r["phases"]) > 1]
            print(f"| {problem} | {config} | {sum(r['solved'] for r in rs)}/{len(rs)} | "
                  f"{med([r['nodes'] for r in rs])} | {med([r['checks'] for r in rs])} | "
                  f"{med([r['wall_s'] for r in rs], '{:.2f}')} | "
                  f"{len(switched) if '>' in config else '-'} | "
                  f"{med([r['phases'][1][1] for r in switched]) if switched else '-'} |")

    print("\n### Region-adaptive sampling against Basic-PRM and OBPRM (until solved, at most 4000 nodes, 8 seeds)\n")
    print("Nodes, checks and times are medians (range) over the solved runs.\n")
    print("| problem | planner | runs solved | nodes | checks | wall s | planner s | hard-region samples |")
    print("|---|---|---|---|---|---|---|---|")
    for problem in ["rigid-walls", "BugTrap_planar"]:
        for config in ["basic-prm", "obprm", "adaptive-prm", "adaptive-prm d=10"]:
            rs = results[("adaptive", problem, config)]
            ok = [r for r in rs if r["solved"]]
            hard = med([100 * r["hard"] / r["samples"] for r in rs], "{:.0f}") + " %" if config.startswith("adaptive") else "-"
            print(f"| {problem} | {config} | {len(ok)}/{len(rs)} | {med([r['nodes'] for r in ok])} | "
                  f"{med([r['checks'] for r in ok])} | {med([r['wall_s'] for r in ok], '{:.2f}')} | "
                  f"{med([r['planner_s'] for r in ok], '{:.2f}')} | {hard} |")


if __name__ == "__main__":
    main()
