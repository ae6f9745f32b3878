"""OMPL's lazy planners (LBKPIECE1, and LazyPRM-style planners where the bindings have them)
recorded with contract 2.4's lazy events.

A lazy planner joins states without checking the motion and checks motions only later (on a
candidate path), removing what fails. The bridge sees the checks, not the joins: each vertex of
OMPL's final graph becomes a node when OMPL first asks about it (or at the end, if it never
does), joined to its tree parent (or, for a roadmap, to its neighbours already logged) by an
edge placed unchecked; a motion check of such an edge is an `/edges/checked` message. A failed
check from a vertex that survived to a state that did not is a node OMPL removed: it is logged
as a node of that vertex's tree, its unchecked edge, the failed check and `/nodes/removed`. So
the log's graph as it stands at the end is OMPL's final graph (tested, python/tests/
check_ompl_bridge.py); what the bridge cannot see is the nodes OMPL removed with a removed
ancestor (its subtree) without checking them, and when OMPL made each join.
"""

from planscope_log import Writer

#: Lazy planners by lower-case name; those the installed OMPL has are recorded this way.
LAZY = {"lbkpiece1", "lazyrrt", "lazylbtrrt", "lazyprm", "lazyprmstar"}


def write(rec, planner, out, seed, solved, elapsed, g, params, step, path, software, query):
    """The log of one lazy planner's solve; returns what was mapped (as `bridge._write`)."""
    tree = g.tree_graph
    node, cfg, tree_of = {}, {}, {}
    # Pairs of nodes joined in the log's graph, and those of them not checked yet.
    joined, unchecked = set(), set()
    neighbours = {}
    for e in g.edges:
        a, b = tuple(e)
        neighbours.setdefault(a, []).append(b)
        neighbours.setdefault(b, []).append(a)
    adjacency = {}
    stats = {"removed": 0, "unmapped": 0, "late": 0}
    # OMPL's solution path, by canonical vertex: the log's witness query says it is solved
    # the moment the log's graph holds every step of it (once OMPL has checked its motions).
    on_path = [g.vertex.get(q) for q in path]
    solution_logged = False
    purpose = "extend" if tree else "connect"
    last = 0
    with Writer(out, rec.cfg, rec.space, f"ompl-{planner}", params, seed=seed,
                resolution=rec.resolution, expansion_step=step,
                extra_files={k: v for k, v in rec.files.items() if k != rec.cfg.name},
                name=rec.name, software=software) as log:

        def join(a, b, at, it):
            log.edge(a, b, length=rec.space.distance(cfg[a], cfg[b]), checks=0,
                     unchecked=True, purpose=purpose, iteration=it, at_ns=at)
            key = frozenset((a, b))
            joined.add(key)
            unchecked.add(key)
            adjacency.setdefault(a, set()).add(b)
            adjacency.setdefault(b, set()).add(a)

        def unjoin(a, b):
            key = frozenset((a, b))
            joined.discard(key)
            unchecked.discard(key)
            adjacency.get(a, set()).discard(b)
            adjacency.get(b, set()).discard(a)

        def new_node(q, parent, t, at, it):
            n = log.node(list(q), tree=t, parent=parent, iteration=it, at_ns=at)
            cfg[n], tree_of[n] = q, t
            return n

        def ensure(v, at, it):
            """Canonical vertex `v` as a node, its not yet logged tree ancestors first."""
            chain, x = [], v
            while x is not None and x not in node and len(chain) <= len(g.config):
                chain.append(x)
                ps = sorted(g.parents.get(x, ())) if tree else []
                x = next((p for p in ps if p in node), ps[0] if ps else None)
            for x in reversed(chain):
                p = next((p for p in sorted(g.parents.get(x, ())) if p in node), None) \
                    if tree else None
                t = (tree_of[node[p]] if p is not None else g.tree[x]) if tree else None
                n = new_node(g.config[x], None if p is None else node[p], t, at, it)
                node[x] = n
                if p is not None:
                    join(node[p], n, at, it)
                if not tree:
                    for w in neighbours.get(x, ()):
                        if w in node and w != x:
                            join(node[w], n, at, it)
            return node[v]

        def report(at):
            """The witness query answered by OMPL's path, if the log's graph has all of it."""
            if None in on_path or any(v not in node for v in on_path):
                return False
            ids = [node[v] for v in on_path]
            ids = [n for i, n in enumerate(ids) if i == 0 or n != ids[i - 1]]
            if not all(frozenset(p) in joined for p in zip(ids, ids[1:])):
                return False
            return query(log, rec, cfg, ids, at)

        for v in g.starts:
            if tree:
                ensure(v, 0, 0)
        for call in rec.calls:
            at = last = max(last, call[-1])
            it = log.iteration()
            if call[0] == "state":
                _, q, ok, _ = call
                log.sample(list(q), ok, purpose="state" if tree else "node", iteration=it,
                           at_ns=at)
                v = g.vertex.get(q)
                if ok and v is not None:
                    ensure(v, at, it)
                continue
            _, q1, q2, ok, checks, _ = call
            v1, v2 = g.vertex.get(q1), g.vertex.get(q2)
            if v1 is not None and v2 is not None:
                a, b = ensure(v1, at, it), ensure(v2, at, it)
                key = frozenset((a, b))
                if key in unchecked:
                    log.edge_checked(a, b, ok, checks, iteration=it, at_ns=at)
                    unchecked.discard(key)
                    if not ok:
                        unjoin(a, b)
                else:
                    # A motion that is no join the log holds (between trees, say): an attempt,
                    # added when OMPL's graph has the edge.
                    added = ok and frozenset((v1, v2)) in g.edges and key not in joined \
                        and a != b
                    log.edge(a, b, ok, added, checks=checks,
                             length=rec.space.distance(q1, q2), purpose=purpose,
                             iteration=it, at_ns=at)
                    if added:
                        joined.add(key)
                        adjacency.setdefault(a, set()).add(b)
                        adjacency.setdefault(b, set()).add(a)
                if path and not solution_logged:
                    solution_logged = report(at)
                continue
            if v1 is None and v2 is None:
                stats["unmapped"] += 1
                log.sample(list(q1), True, purpose="motion-start", checks=0, iteration=it,
                           at_ns=at)
                continue
            # One end survived, the other did not: a node OMPL joined and then removed.
            keep, gone = (v1, q2) if v1 is not None else (v2, q1)
            a = ensure(keep, at, it)
            c = new_node(gone, a if tree else None, tree_of[a], at, it)
            join(a, c, at, it)
            log.edge_checked(a, c, ok, checks, iteration=it, at_ns=at)
            # Not in OMPL's final graph: gone with its edge (a valid one with the node).
            unjoin(a, c)
            log.node_removed(c, checks=0, purpose="invalid" if not ok else "pruned",
                             iteration=it, at_ns=at)
            stats["removed"] += 1
        end = max(last, int(elapsed * 1e9))
        for v in range(len(g.config)):
            if g.canon[v] == v and v not in node:
                stats["late"] += 1
                ensure(v, end, log.counts["iterations"])
        # Joins of OMPL's graph the log has not placed (trees joined without a check seen).
        for e in g.edges:
            a, b = (node[v] for v in e)
            if frozenset((a, b)) not in joined:
                join(a, b, end, log.counts["iterations"])
        if path and not solution_logged:
            solution_logged = report(end)
        log.total_ns = end
        log.stop_reason = "solved" if solved else "time"
        counts = dict(log.counts)
    return {"nodes": counts["nodes"], "edges": counts["edges"],
            "edges_added": counts["edges_added"], "unmapped_motions": stats["unmapped"],
            "late_vertices": stats["late"], "removed_nodes": stats["removed"],
            "moved_parents": 0, "trees": g.trees if tree else None, "solved": solved,
            "solution_logged": solution_logged, "seconds": elapsed, "calls": len(rec.calls),
            "motions": sum(c[0] == "motion" for c in rec.calls)}
