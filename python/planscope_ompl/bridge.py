"""OMPL's planners recorded: a validity checker and a motion validator that log every call,
with the time OMPL's `solve` made it, mapped onto planscope's samples, nodes, edge attempts,
growth attempts and trees.

What the bridge sees is what OMPL asks its checkers, in order: each state check (a sample) and
each motion check (an edge attempt). It cannot see which state OMPL keeps, so after `solve` it
reads the planner's graph (`PlannerData`) and replays the calls onto it (`graph.py`): the log's
nodes, edges, trees and parents are OMPL's, each event at the time of its call, the run's time
OMPL's solve time; the log is written after `solve` returns, outside its clock. What it cannot
see: states OMPL draws without checking them (RRT's random targets appear only as motion ends),
nearest-neighbour work, the time per phase, and changes to the graph after a node is added
(RRT*'s rewiring, the informed planners' pruning). Lazy planners (LBKPIECE1) are recorded with
contract 2.4's unchecked edges, later checks and removed nodes (`lazy.py`).
"""
import inspect
import math
import sys
import time
from pathlib import Path

from ompl import base as ob, geometric as og, util as ou

from planscope_log import Space, Writer
from . import lazy
from .graph import Graph, Replay
from .omplapp import Problem, read_cfg



def _planners():
    """Every geometric planner of the installed OMPL's bindings, by lower-case name."""
    out = {}
    for name in dir(og):
        c = getattr(og, name)
        if inspect.isclass(c) and issubclass(c, ob.Planner) and c is not ob.Planner:
            out[name.lower()] = c
    return out


PLANNERS = _planners()
# Planners whose graphs are roadmaps; every other geometric planner of OMPL grows trees.
ROADMAPS = {"prm", "prmstar", "lazyprm", "lazyprmstar", "spars", "spars2"}
# The planners whose logs CI checks to be OMPL's own graph exactly (python/tests/
# check_ompl_bridge.py: nodes, edges, components, parents, every motion check, OMPL's clock);
# the others are recorded the same way, and say so when run.
CHECKED = {"prm", "prmstar", "rrt", "rrtconnect", "kpiece1", "bkpiece1", "fmt", "lbkpiece1"}
# Whether the installed bindings hand a Python motion validator OMPL's partial-motion checks
# (`checkMotionWithLastValid`); PyPI `ompl` 2.0.1's do not.
MOTION_PARTIAL = hasattr(ob.MotionValidator, "checkMotionWithLastValid")


def _setter(key):
    return "set" + "".join(w[:1].upper() + w[1:] for w in key.split("_"))


def _settable(pl):
    """The parameters `--set` can give `pl`: its setters, in snake case."""
    skip = {"setup", "setProblemDefinition", "setName", "setPlannerInput", "setPlannerProgressProperty"}
    names = []
    for m in dir(pl):
        if m.startswith("set") and len(m) > 3 and m not in skip and callable(getattr(pl, m, None)):
            names.append("".join("_" + c.lower() if c.isupper() else c for c in m[3:]).lstrip("_"))
    return sorted(names)


def _value(text):
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        return int(text)
    except ValueError:
        return float(text)


def parse_sets(sets):
    """`key=value` strings as (key, value) pairs; a malformed one raises ValueError."""
    out = []
    for s in sets or []:
        key, eq, val = s.partition("=")
        if not eq or not key.strip():
            raise ValueError(f"--set {s!r}: give key=value (e.g. range=0.5)")
        try:
            out.append((key.strip(), _value(val)))
        except ValueError:
            raise ValueError(f"--set {s!r}: {val!r} is not a number or true/false") from None
    return out


def apply_sets(pl, planner, sets):
    """Calls `pl`'s setter for each (key, value) (OMPL's parameter names: range, goal_bias,
    ...); returns them as the log's parameters (numbers; true/false as 1/0)."""
    params = {}
    for key, val in sets:
        f = getattr(pl, _setter(key), None)
        if f is None or not callable(f):
            raise ValueError(f"--set {key}: {planner} has no parameter {key!r} "
                             f"(it has: {', '.join(_settable(pl))})")
        try:
            f(val)
        except TypeError as e:
            raise ValueError(f"--set {key}={val}: {planner} refuses it ({e})") from None
        params[key] = float(val)
    return params


class Recorded:
    """An OMPL.app problem set up in OMPL with logging checkers."""

    def __init__(self, cfg):
        self.cfg = Path(cfg)
        self.problem = Problem(str(cfg))
        p = read_cfg(str(cfg))
        self.name = p.get("name", self.cfg.stem)
        self.planar = self.problem.planar
        self.files = {self.cfg.name: self.cfg.read_bytes()}
        for key in ("robot", "world"):
            f = self.cfg.parent / p[key]
            self.files[f.name] = f.read_bytes()
        axes = "xy" if self.planar else "xyz"
        self.start = self._pose(p, "start", axes)
        self.goal = self._pose(p, "goal", axes)
        self.space = Space(self.problem.bounds, "so2" if self.planar else "so3")
        self.calls = []
        # The checkers' clock: nanoseconds since `solve` was called.
        self.t0 = time.monotonic_ns()
        self._setup()

    @staticmethod
    def _pose(p, which, axes):
        t = [float(p[f"{which}.{a}"]) for a in axes]
        if len(axes) == 2:
            return t + [float(p[f"{which}.theta"])]
        angle = float(p[f"{which}.theta"])
        ax = [float(p[f"{which}.axis.{a}"]) for a in "xyz"]
        n = math.sqrt(sum(x * x for x in ax)) or 1.0
        s = math.sin(angle / 2)
        return t + [ax[0] / n * s, ax[1] / n * s, ax[2] / n * s, math.cos(angle / 2)]

    def config(self, s):
        """A state in planscope's layout (x y theta, or x y z qx qy qz qw)."""
        if self.planar:
            return (s.getX(), s.getY(), s.getYaw())
        r = s.rotation()
        return (s.getX(), s.getY(), s.getZ(), r.x, r.y, r.z, r.w)

    def _set(self, s, q):
        s.setX(q[0])
        s.setY(q[1])
        if self.planar:
            s.setYaw(q[2])
        else:
            s.setZ(q[2])
            r = s.rotation()
            r.x, r.y, r.z, r.w = q[3:7]

    def _setup(self):
        space = ob.SE2StateSpace() if self.planar else ob.SE3StateSpace()
        b = ob.RealVectorBounds(len(self.problem.bounds))
        for i, (lo, hi) in enumerate(self.problem.bounds):
            b.setLow(i, lo)
            b.setHigh(i, hi)
        space.setBounds(b)
        si = ob.SpaceInformation(space)
        rec = self

        class Validity(ob.StateValidityChecker):
            def isValid(self, s):
                q = rec.config(s)
                ok = si.satisfiesBounds(s) and not rec.problem.collides(q)
                rec.calls.append(("state", q, ok, time.monotonic_ns() - rec.t0))
                return ok

        class Motion(ob.MotionValidator):
            # OMPL's DiscreteMotionValidator: the states at OMPL's own segment count, in order.
            def _walk(self, s1, s2):
                """(valid, checks, segments): the first invalid state is at checks / segments."""
                n = space.validSegmentCount(s1, s2)
                tmp = space.allocState()
                ok, checks = True, 0
                for i in range(1, n + 1):
                    space.interpolate(s1, s2, i / n, tmp)
                    checks += 1
                    if not (si.satisfiesBounds(tmp) and not rec.problem.collides(rec.config(tmp))):
                        ok = False
                        break
                rec.calls.append(("motion", rec.config(s1), rec.config(s2), ok, checks,
                                  time.monotonic_ns() - rec.t0))
                return ok, checks, n

            def checkMotion(self, s1, s2):
                return self._walk(s1, s2)[0]

            # The partial-motion form (`checkMotion(s1, s2, lastValid)`), under the name OMPL's
            # newer nanobind bindings forward it by (MOTION_PARTIAL): the fraction of the
            # motion before its first invalid state, and that state written into `last`, as
            # DiscreteMotionValidator does. PyPI `ompl` 2.0.1's bindings never call it (their
            # three-argument form calls `checkMotion(s1, s2)` and leaves lastValid as the
            # planner set it), so there KPIECE1-style planners drop the valid prefix.
            def checkMotionWithLastValid(self, s1, s2, last):
                ok, checks, n = self._walk(s1, s2)
                if ok:
                    return True, 1.0
                fraction = (checks - 1) / n
                if last is not None:
                    space.interpolate(s1, s2, fraction, last)
                return False, fraction

        # The checkers must outlive the planner: keep references.
        self._validity, self._motion = Validity(si), Motion(si)
        si.setStateValidityChecker(self._validity)
        si.setMotionValidator(self._motion)
        si.setup()
        self.si, self.ompl_space = space, si
        self.resolution = space.getLongestValidSegmentLength()
        start, goal = space.allocState(), space.allocState()
        self._set(start, self.start)
        self._set(goal, self.goal)
        self.ss = og.SimpleSetup(si)
        self.ss.setStartAndGoalStates(start, goal)
        self._states = (start, goal)

    def planner(self, planner, sets=()):
        """OMPL's `planner` on this problem with the (key, value) parameters `sets`; returns it
        and the parameters as the log records them."""
        pl = PLANNERS[planner](self.ompl_space)
        return pl, apply_sets(pl, planner, sets)

    def solve(self, pl, seconds):
        """Runs the planner `pl` for at most `seconds`; returns (solved, OMPL's solve time in
        seconds). The checkers' calls before `solve` (setup's) are dropped: the log is
        `solve`'s, on its clock."""
        self.ss.setPlanner(pl)
        self.ss.setup()
        self.calls.clear()
        self.t0 = time.monotonic_ns()
        solved = bool(self.ss.solve(seconds)) and self.ss.haveExactSolutionPath()
        return solved, self.ss.getLastPlanComputationTime()


def record(cfg, planner, out, seed=1, seconds=1.0, sets=(), graph_out=None):
    """Plans on OMPL.app problem `cfg` with OMPL's `planner` (any geometric planner of the
    installed OMPL, by lower-case name) and its parameters `sets` ((key, value) pairs, OMPL's
    names), and writes the log `out`. Everything is checked before planning starts.

    Returns a dict of what was mapped (nodes, edges, unmapped motions, solved). With
    `graph_out`, OMPL's own graph (PlannerData's vertices, tags, edges, start and goal vertices)
    and its solve time are also written there as JSON, for a check of the log against it."""
    if planner not in PLANNERS:
        raise ValueError(f"planner {planner!r}: the installed OMPL has "
                         f"{', '.join(sorted(PLANNERS))}")
    # OMPL's one seed per process, set before any random number is drawn.
    ou.RNG.setSeed(int(seed))
    ou.setLogLevel(ou.LOG_WARN)
    rec = Recorded(cfg)
    pl, params = rec.planner(planner, sets)
    solved, elapsed = rec.solve(pl, seconds)
    pd = ob.PlannerData(rec.ompl_space)
    pl.getPlannerData(pd)
    if graph_out is not None:
        _dump(rec, pd, elapsed, solved, graph_out)
    tree = planner not in ROADMAPS
    graph = Graph(pd, rec.config, tree, rec.start, rec.goal)
    step = None
    if tree and hasattr(pl, "getRange"):
        params["range"] = pl.getRange()
        step = pl.getRange()
    path = []
    if solved:
        path = [rec.config(s) for s in rec.ss.getSolutionPath().getStates()]
    if planner in lazy.LAZY:
        return lazy.write(rec, planner, out, seed, solved, elapsed, graph, params, step, path,
                          ("planscope_ompl", ou_version()), _query)
    return _write(rec, planner, out, seed, solved, elapsed, graph, params, step, path)


def _dump(rec, pd, elapsed, solved, path):
    import json
    n = pd.numVertices()
    Path(path).write_text(json.dumps({
        "vertices": [list(rec.config(pd.getVertex(i).getState())) for i in range(n)],
        "tags": [pd.getVertex(i).getTag() for i in range(n)],
        "edges": [[i, j] for i in range(n) for j in pd.getEdges(i)],
        "starts": [pd.getStartIndex(i) for i in range(pd.numStartVertices())],
        "goals": [pd.getGoalIndex(i) for i in range(pd.numGoalVertices())],
        "motion_checks": sum(c[0] == "motion" for c in rec.calls),
        "state_checks": sum(c[0] == "state" for c in rec.calls),
        "seconds": elapsed, "solved": solved}))


def _write(rec, planner, out, seed, solved, elapsed, g, params, step, path):
    """The log of one solve: the checkers' calls replayed onto OMPL's graph `g`, each event at
    the time its call was made, the run's time OMPL's."""
    r = Replay(g)
    tree = g.tree_graph
    adjacency = {}
    cfgs = {}
    trees = {}
    total = int(elapsed * 1e9)
    last = 0
    reported = False
    with Writer(out, rec.cfg, rec.space, f"ompl-{planner}", params, seed=seed,
                resolution=rec.resolution, expansion_step=step,
                extra_files={k: v for k, v in rec.files.items() if k != rec.cfg.name},
                name=rec.name, software=("planscope_ompl", ou_version())) as log:

        def add(v, at, sample=None, parent=None):
            t = None
            if tree:
                # A copy of a state in two trees is logged in the tree that reached it first.
                t = g.tree[v] if parent is None else trees[parent]
                trees[v] = t
            n = log.node(list(g.config[v]), sample=sample, tree=t,
                         parent=None if parent is None else r.node[parent], at_ns=at)
            r.node[v] = n
            cfgs[n] = g.config[v]
            if parent is not None:
                join(parent, v)
            return n

        def join(a, b):
            r.added.add(frozenset((a, b)))
            na, nb = r.node[a], r.node[b]
            adjacency.setdefault(na, []).append(nb)
            adjacency.setdefault(nb, []).append(na)
            r.union(na, nb)

        for v in g.starts:
            if tree and v not in r.node:
                add(v, 0)
        for call in rec.calls:
            at = last = max(last, call[-1])
            it = log.iteration()
            if call[0] == "state":
                _, q, ok, _ = call
                s = log.sample(list(q), ok, purpose="state" if tree else "node", iteration=it,
                               at_ns=at)
                v = g.vertex.get(q)
                if ok and v is not None and v not in r.node and (not tree or g.is_root(v)):
                    # PRM's milestones, and a tree's roots (RRTConnect's goal tree).
                    add(v, at, sample=None if tree else s)
                continue
            _, q1, q2, ok, checks, _ = call
            v1, v2 = g.vertex.get(q1), g.vertex.get(q2)
            new = site = None
            if ok and tree:
                for c, o in ((v2, v1), (v1, v2)):
                    if c is not None and o is not None:
                        p = r.creatable(c, o)
                        if p is not None:
                            new, site = add(c, at, parent=p), p
                            break
            if site is None:
                if not tree and ok:
                    for v in (v1, v2):
                        if v is not None and v not in r.node:
                            add(v, at)
                # The motion's own start if it is a node, else its end (the goal tree's).
                site = v1 if v1 in r.node else v2 if v2 in r.node else None
            if site is None:
                # Neither end is a node (PRM's random bounce walks start from states it never
                # keeps): the motion's start is logged as a sample of its own, with no checks
                # (they are the motion's), so the log still counts every motion check.
                r.unmapped += 1
                log.sample(list(q1), True, purpose="motion-start", checks=0, iteration=it,
                           at_ns=at)
                continue
            other = v2 if site == v1 else v1
            target = q2 if site == v1 else q1
            b = r.node.get(other) if other is not None else None
            key = frozenset((site, other)) if other is not None else None
            is_added = new is not None
            # A tree's only other edges are those that join two trees (where they met).
            graph_edge = not tree or trees[site] != trees[other] if b is not None else False
            if not is_added and ok and b is not None and key in g.edges and key not in r.added \
                    and graph_edge:
                join(site, other)
                is_added = True
            d = rec.space.distance(q1, q2)
            log.edge(r.node[site], b, ok, is_added, checks=checks, length=d,
                     target=None if b is not None else list(target),
                     purpose="extend" if tree else "connect", iteration=it, at_ns=at)
            if tree:
                log.growth(r.node[site], list(target), "reached" if ok else "trapped", d,
                           tree=trees[site], new_node=new, iteration=it, at_ns=at)
            if not reported and r.connected():
                # The first moment the log's graph joins a start and a goal.
                reported = _query(log, rec, cfgs, r.path(adjacency), at)
        missing = [v for v in range(len(g.config)) if g.canon[v] == v and v not in r.node]
        end = max(last, total)
        for v in _parents_first(g, missing, r):
            ps = [p for p in g.parents.get(v, ()) if p in r.node]
            add(v, end, parent=ps[0] if ps else None)
        solution_logged = False
        if path:
            vs = [g.vertex.get(q) for q in path]
            ids = [r.node.get(v) for v in vs]
            # OMPL's final path is the log's only if its every step is an added edge: a
            # rewired tree's path (RRT*, BIT*) may use edges the log could not add.
            steps = {frozenset(p) for p in zip(vs, vs[1:]) if p[0] != p[1]}
            if None not in ids and steps <= r.added:
                solution_logged = _query(log, rec, cfgs, [n for i, n in enumerate(ids)
                                                          if i == 0 or n != ids[i - 1]], end)
        log.total_ns = end
        log.stop_reason = "solved" if solved else "time"
        nodes = log.counts["nodes"]
        counts = dict(log.counts)
    return {"nodes": nodes, "edges": counts["edges"], "edges_added": counts["edges_added"],
            "unmapped_motions": r.unmapped, "late_vertices": len(missing),
            "moved_parents": r.moved_parents, "trees": g.trees if tree else None,
            "solved": solved, "solution_logged": solution_logged, "seconds": elapsed,
            "calls": len(rec.calls),
            "motions": sum(c[0] == "motion" for c in rec.calls)}


def _query(log, rec, cfgs, ids, at):
    """The witness query start-goal answered by the node path `ids` (`cfgs`: node ->
    configuration); True if it was."""
    if not ids:
        return False
    qs = [cfgs[n] for n in ids]
    length = sum(rec.space.distance(qs[i], qs[i + 1]) for i in range(len(qs) - 1))
    log.query("start-goal", rec.start, rec.goal, ids, length, at_ns=at)
    return True


def _parents_first(g, vs, r):
    """`vs` (vertices never logged) ordered so that a parent comes before its children."""
    left = list(vs)
    out = []
    placed = set(r.node)
    while left:
        keep = []
        for v in left:
            ps = g.parents.get(v, set())
            if not ps or ps & placed or not ps & set(left):
                out.append(v)
                placed.add(v)
            else:
                keep.append(v)
        if len(keep) == len(left):
            out += keep
            break
        left = keep
    return out


def ou_version():
    try:
        from importlib.metadata import version
        return "ompl " + version("ompl")
    except Exception:  # noqa: BLE001 (the version is informative only)
        return "ompl"


def main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(prog="python -m planscope_ompl",
                                 description="Record an OMPL planner on an OMPL.app problem.")
    ap.add_argument("cfg", help="OMPL.app problem (.cfg)")
    ap.add_argument("--planner", default="rrtconnect",
                    help=f"any geometric planner of the installed OMPL: {', '.join(sorted(PLANNERS))}")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a planner parameter by OMPL's name (range=0.5, goal_bias=0.1); repeatable")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--time", type=float, default=1.0, help="OMPL's solve time limit (s)")
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args(argv)
    if not Path(a.cfg).is_file():
        print(f"error: {a.cfg}: no such OMPL.app problem file", file=sys.stderr)
        return 2
    try:
        sets = parse_sets(a.set)
        if a.planner not in PLANNERS:
            raise ValueError(f"--planner {a.planner}: the installed OMPL has "
                             f"{', '.join(sorted(PLANNERS))}")
        if a.planner not in CHECKED:
            print(f"note: ompl-{a.planner} is recorded as the checked planners are "
                  f"({', '.join(sorted(CHECKED))}), but its log is not yet checked against "
                  "OMPL's own graph", file=sys.stderr)
        r = record(a.cfg, a.planner, a.out, a.seed, a.time, sets)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{a.out}: ompl-{a.planner} {'solved' if r['solved'] else 'not solved'} in "
          f"{r['seconds']:.2f} s; {r['nodes']} nodes, {r['edges']} motion checks "
          f"({r['edges_added']} edges), {r['unmapped_motions']} motions outside the graph, "
          f"{r['late_vertices']} vertices never checked")
    return 0
