#!/usr/bin/env python3
"""CI check of planscope's C ABI with OMPL's C++ planners (capi/examples/record_ompl, built by
capi/build.sh against Debian's libompl-dev): RRTConnect, RRT and KPIECE1 on OMPL.app's planar
maze (seeds 1-3) and RRTConnect on Easy (3D), PRM on the maze, each log checked against OMPL's
own PlannerData (the same nodes, edges, components, parents, motion checks and solve time:
python/tests/ompl_graph.py), analyzed by `planscope analyze`, with OMPL's time to its first
solution; the tree planners' graphs recorded equal a plain OMPL run's with OMPL's default
motion validator (the planner is unchanged: partial motions are OMPL's own, KPIECE1's
included); bad input is refused with one line and exit status 2.

Usage: python3 capi/tests/check_record_ompl.py RECORD_OMPL PLANSCOPE OMPL_RESOURCES OUT_DIR
"""
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "python" / "tests"))
sys.path.insert(0, str(HERE.parents[1] / "python"))
from ompl_graph import against_ompl  # noqa: E402


def run(record, *args):
    done = subprocess.run([str(record), *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, (args, done.returncode, done.stderr)
    return json.loads(done.stdout.strip().splitlines()[-1])


def one(record, planscope, cfg, planner, seed, out, seconds=5.0):
    log = out / f"cpp-{planner}-{cfg.stem}-{seed}.mcap"
    dump = log.with_suffix(".json")
    got = run(record, cfg, planner, seed, seconds, log, dump)
    ompl = json.loads(dump.read_text())
    # PRM's second thread makes its runs differ under one seed, so only its log is checked.
    diff = against_ompl(planner, log, ompl, exact=True)
    assert not diff, diff
    s = json.loads(subprocess.run([planscope, "analyze", str(log), "--format", "json"],
                                  check=True, capture_output=True).stdout)
    assert s["nodes"] == got["nodes"] and s["planner"] == f"ompl-cpp-{planner}", (s["nodes"], got)
    if planner != "prm":
        plain = run(record, cfg, planner, seed, seconds, "--plain")
        assert (plain["vertices"], plain["edges"]) == (got["vertices"], got["edges"]), \
            f"{planner} seed {seed}: recorded {got}, plain OMPL {plain}"
        assert got["unmapped_motions"] == 0 and got["late_vertices"] == 0, got
        if got["solved"]:
            t = s["first_solution"]["seconds"]
            assert abs(t - ompl["seconds"]) <= 0.05 * ompl["seconds"], (planner, t, ompl["seconds"])
            assert s["components"] == 1, s["components"]
    v = s["visibility"]
    print(f"C++ {planner} {cfg.stem} seed {seed}: {s['nodes']} nodes, {ompl['motion_checks']} "
          f"motions, OMPL's graph; V_g low+mid {v['low'] + v['mid']:.2f}; solved {got['solved']} "
          f"at {ompl['seconds']:.3f} s" + (f" (plain OMPL: {got['vertices']} vertices too)"
                                          if planner != "prm" else ""))
    return log


def advanced(log):
    """Growth attempts of `log` that advanced part of the way (OMPL's partial motions)."""
    from mcap.reader import make_reader
    from planscope_log.messages import read_messages
    with open(log, "rb") as f:
        return sum(m["outcome"] == "advanced"
                   for _, _, m in read_messages(make_reader(f), topics=["/growth"]))


def main(record, planscope, resources, out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    resources = Path(resources)
    maze, easy = resources / "2D" / "Maze_planar.cfg", resources / "3D" / "Easy.cfg"
    for f in (maze, easy):
        assert f.is_file(), f"{f}: OMPL.app's problem is needed"
    for planner in ("rrtconnect", "rrt", "kpiece1"):
        for seed in (1, 2, 3):
            log = one(record, planscope, maze, planner, seed, out)
            if planner == "kpiece1":
                # KPIECE1 keeps the valid part of a failed motion: such growths advanced.
                assert advanced(log) > 0, f"kpiece1 seed {seed}: no partial motion logged"
    one(record, planscope, easy, "rrtconnect", 1, out, seconds=20.0)
    one(record, planscope, maze, "prm", 1, out, seconds=1.0)
    # Bad input: one line naming it, exit status 2, no log written.
    for args, words in [([out / "none.cfg", "rrt", 1, 1, out / "x.mcap"], ["none.cfg"]),
                        ([maze, "warp", 1, 1, out / "x.mcap"], ["warp", "rrtconnect"])]:
        done = subprocess.run([str(record), *map(str, args)], capture_output=True, text=True)
        assert done.returncode == 2 and all(w in done.stderr for w in words), (args, done.stderr)
        assert len(done.stderr.strip().splitlines()) == 1 and not (out / "x.mcap").exists()
    # A log is not written over the problem itself, nor over a folder.
    for target in (maze, out):
        before = maze.read_bytes()
        done = subprocess.run([str(record), str(maze), "rrt", "1", "1", str(target)],
                              capture_output=True, text=True)
        assert done.returncode == 2 and str(target) in done.stderr, (target, done.stderr)
        assert len(done.stderr.strip().splitlines()) == 1, done.stderr
        assert maze.read_bytes() == before
    print("C ABI: OMPL's C++ RRTConnect, RRT, KPIECE1 and PRM recorded; every log is OMPL's graph")


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(*sys.argv[1:])
