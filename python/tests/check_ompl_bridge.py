#!/usr/bin/env python3
"""CI check of planscope_ompl: OMPL's PRM, RRT, RRTConnect and KPIECE1 (PyPI `ompl`) on an
OMPL.app problem, each log analyzed by `planscope analyze`: the nodes and edges are OMPL's
graph's, failed motions are logged (so some growth site has V_g < 1), the problem and its meshes
are embedded, and OMPL's solution is the log's witness-query path. Every other geometric
planner of the installed OMPL is recorded by name and its log analyzes with the bridge's node
count (their graphs are not yet checked against OMPL's: issue "OMPL faithfully", item 2);
`--set` reaches OMPL's setters and is recorded; unknown names are refused before planning.

Usage: python3 python/tests/check_ompl_bridge.py PLANSCOPE CFG OUT_DIR
"""
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from planscope_ompl.bridge import CHECKED, MOTION_PARTIAL, PLANNERS, Recorded, record  # noqa: E402
from ompl_graph import against_ompl  # noqa: E402


# Planners whose log is checked to be OMPL's graph exactly: every configuration of PlannerData a
# node, every edge an added edge and nothing else, the same components, each tree node's parent
# its PlannerData neighbour towards the root, every motion check an edge attempt. The others are
# recorded and analyzed, and what differs is printed: RRT*'s rewiring and the informed planners'
# pruning change the graph after a node is added, which the contract cannot say yet. LBKPIECE1,
# lazy, is checked as the graph as it stands at the end (contract 2.4's removals taken out).
EXACT = CHECKED
# Lazy planners: their joins are never seen, only their checks (no growth attempts to count).
LAZY = {"lbkpiece1"}
# Planners that stop at their first solution: OMPL's solve time is its time to that solution.
# (PRM stops too, but its second thread looks for a solution only every few milliseconds, so
# the roadmap joins start and goal before OMPL notices: its log's solution may only be earlier.)
FIRST_SOLUTION = {"rrt", "rrtconnect", "kpiece1", "bkpiece1"}


def run_one(planscope, cfg, planner, out, seconds=2.0, seed=1):
    log = out / f"ompl-{planner}-{Path(cfg).stem}-{seed}.mcap"
    dump = log.with_suffix(".json")
    # One planner per process: OMPL's seed can only be set before its first random number.
    code = ("import sys, json; sys.path.insert(0, sys.argv[1]);"
            "from planscope_ompl.bridge import record;"
            "print(json.dumps(record(sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[7]),"
            " float(sys.argv[5]), graph_out=sys.argv[6])))")
    done = subprocess.run([sys.executable, "-c", code, str(HERE.parent), str(cfg), planner,
                           str(log), str(seconds), str(dump), str(seed)], check=True,
                          capture_output=True, text=True)
    mapped = json.loads(done.stdout.strip().splitlines()[-1])
    ompl = json.loads(dump.read_text())
    s = json.loads(subprocess.run([planscope, "analyze", str(log), "--format", "json"],
                                  check=True, capture_output=True).stdout)
    end = s["run_end"]["counts"]
    assert s["planner"] == f"ompl-{planner}", s["planner"]
    assert s["nodes"] == mapped["nodes"], (s["nodes"], mapped)
    diff = against_ompl(planner, log, ompl, planner in EXACT)
    if planner not in EXACT:
        print(f"ompl-{planner}: {s['nodes']} nodes, {end['edges']} motions; differs from "
              f"OMPL's graph in {diff or 'nothing'}")
        return None
    if planner in FIRST_SOLUTION and ompl["solved"]:
        # The log's clock is OMPL's: its first solution is when OMPL's solve returned.
        got = s["first_solution"]["seconds"]
        assert abs(got - ompl["seconds"]) <= 0.05 * ompl["seconds"], (planner, got, ompl)
    elif ompl["solved"]:
        assert s["first_solution"]["seconds"] <= ompl["seconds"], (planner, s["first_solution"])
    assert s["nodes"] > 1, (s["nodes"], mapped)
    assert end["edges"] > end["edges_added"], f"{planner}: no failed motion was logged"
    v = s["visibility"]
    assert v["low"] + v["mid"] > 0 or planner in LAZY, \
        f"{planner}: every growth site has V_g = 1: {v}"
    if planner in LAZY:
        assert mapped["removed_nodes"] > 0, f"{planner}: no node was taken out: {mapped}"
    if mapped["solved"]:
        assert s["first_solution"] is not None, f"{planner}: OMPL solved, the log did not"
        # Roadmaps and FMT*'s keep states no edge reaches; the other trees are one component.
        assert s["components"] == 1 or planner in ("prm", "prmstar", "fmt", "bfmt"), \
            f"{planner}: solved with {s['components']} components"
    info = subprocess.run([planscope, "info", str(log)], check=True, capture_output=True,
                          text=True).stdout
    for f in ("problem/" + Path(cfg).name, ".dae"):
        assert f in info, (f, info)
    print(f"ompl-{planner}: {s['nodes']} nodes, {end['edges']} motions ({end['edges_added']} "
          f"edges), {mapped['trees'] or 'no'} trees, V_g low+mid {v['low'] + v['mid']:.2f}, "
          f"solved {mapped['solved']} at {ompl['seconds']:.3f} s (OMPL's clock): OMPL's graph")
    return mapped["solved"]


def check_partial_motions(cfg, tries=2000):
    """The bridge's partial-motion check on blocked motions of `cfg`: the fraction before the
    first invalid state and that state, as OMPL's DiscreteMotionValidator gives them (the last
    valid state is valid, one segment further is not). Returns how many motions were checked."""
    rec = Recorded(cfg)
    space, si = rec.si, rec.ompl_space
    sampler = space.allocDefaultStateSampler()
    s1, s2, last, probe = (space.allocState() for _ in range(4))
    valid = rec._validity.isValid
    seen = 0
    for _ in range(tries):
        sampler.sampleUniform(s1)
        sampler.sampleUniform(s2)
        if not valid(s1):
            continue
        ok, fraction = rec._motion.checkMotionWithLastValid(s1, s2, last)
        n = space.validSegmentCount(s1, s2)
        if ok:
            assert fraction == 1.0, fraction
            continue
        assert 0.0 <= fraction < 1.0 and abs(fraction * n - round(fraction * n)) < 1e-9, (fraction, n)
        space.interpolate(s1, s2, fraction, probe)
        assert space.distance(probe, last) < 1e-9, "the last valid state is not at the fraction"
        assert valid(last), "the last valid state is in collision"
        space.interpolate(s1, s2, fraction + 1.0 / n, probe)
        assert not valid(probe), "the state one segment past the last valid one is free"
        assert rec._motion.checkMotion(s1, s2) is False
        seen += 1
    assert seen > 10, f"only {seen} blocked motions in {tries} tries on {cfg}"
    return seen


def main(planscope, cfg, out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    partial = check_partial_motions(cfg)
    # Whether OMPL's planners reach that check depends on the bindings: PyPI `ompl` 2.0.1's
    # call the two-argument form instead, so KPIECE1 and LBKPIECE1 drop a motion's valid
    # prefix under the bridge (issue "OMPL faithfully", item 4; the C ABI route has it).
    print(f"partial motions: {partial} blocked motions checked; the installed bindings "
          f"{'forward' if MOTION_PARTIAL else 'do not forward'} them to the bridge")
    assert EXACT <= set(PLANNERS), (EXACT, sorted(PLANNERS))
    assert len(PLANNERS) > len(EXACT), f"only {sorted(PLANNERS)} found in OMPL's bindings"
    solved = [run_one(planscope, cfg, p, out) for p in sorted(EXACT)]
    assert any(solved), "no OMPL planner solved the problem"
    # Larger trees, several seeds: RRTConnect's two trees and RRT's one on the planar maze, and
    # LBKPIECE1's lazily checked ones.
    maze = Path(cfg).parent / "Maze_planar.cfg"
    assert maze.is_file(), f"{maze}: OMPL.app's planar maze is needed beside {cfg}"
    for planner in ("rrtconnect", "rrt", "lbkpiece1"):
        for seed in (1, 2, 3):
            run_one(planscope, maze, planner, out, seconds=3.0, seed=seed)
    others = sorted(set(PLANNERS) - EXACT)
    for p in others:
        run_one(planscope, cfg, p, out, seconds=0.5)
    # --set reaches OMPL's setter and the log records it; a parameter the planner does not
    # have, or a planner OMPL does not have, is refused before anything is written.
    cli = [sys.executable, "-m", "planscope_ompl", str(Path(cfg).resolve()), "--time", "0.5"]
    log = out / "set.mcap"
    done = subprocess.run(cli + ["--planner", "rrt", "--set", "range=7.5", "-o", str(log)],
                          cwd=HERE.parent, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    info = subprocess.run([planscope, "info", str(log)], check=True, capture_output=True,
                          text=True).stdout
    assert "ompl-rrt range=7.5" in info, info
    for args, words in [(["--planner", "rrt", "--set", "warp=1"], ["warp", "range"]),
                        (["--planner", "warp-drive"], ["warp-drive", "rrtconnect"]),
                        (["--planner", "rrt", "--set", "range"], ["key=value"])]:
        bad = out / "bad.mcap"
        done = subprocess.run(cli + args + ["-o", str(bad)], cwd=HERE.parent,
                              capture_output=True, text=True)
        assert done.returncode == 2, (args, done.returncode, done.stderr)
        assert all(w in done.stderr for w in words), (args, done.stderr)
        assert "Traceback" not in done.stderr and not bad.exists(), (args, done.stderr)
    # A planner OMPL's bindings do not have is named.
    try:
        record(cfg, "est", str(out / "x.mcap"))
    except ValueError as e:
        assert "est" in str(e)
    else:
        raise AssertionError("an unknown planner was accepted")
    # The command line says what it did and nothing else: no nanobind leak report at exit.
    log = out / "cli.mcap"
    done = subprocess.run([sys.executable, "-m", "planscope_ompl", str(Path(cfg).resolve()), "--planner", "rrt",
                           "--time", "0.5", "-o", str(log)], cwd=HERE.parent,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "nanobind" not in done.stderr and "leaked" not in done.stderr, done.stderr
    assert log.stat().st_size > 0
    subprocess.run([planscope, "info", str(log)], check=True, capture_output=True)
    print(f"ompl bridge: {len(solved)} checked planners recorded and analyzed, {sum(solved)} "
          f"solved; {len(others)} more by name ({', '.join(others)}); "
          f"the command line is quiet ({len(done.stderr.splitlines())} lines on stderr)")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
