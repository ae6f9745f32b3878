"""The check of a planscope log against OMPL's own graph, shared by the Python bridge's CI check
(check_ompl_bridge.py) and the C ABI's (capi/tests/check_record_ompl.py): `dump` is OMPL's
PlannerData as JSON (vertices in planscope's layout, tags, directed edges, start and goal
vertices, the validator's motion checks, OMPL's solve time)."""


def read_log(log):
    """The log's graph as it stands at the end: nodes (id -> (config, tree, parent)) and edges
    (a lazy planner's removals taken out), the motions checked (edge attempts, later checks of
    unchecked edges, and motions from states that are not nodes) and the run end."""
    from mcap.reader import make_reader
    from planscope_log.messages import read_messages
    nodes, added, attempts, end = {}, [], 0, None
    removed = set()
    with open(log, "rb") as f:
        for channel, _, m in read_messages(make_reader(f)):
            if channel.topic == "/nodes":
                nodes[m["node"]] = (tuple(m["config"]), m["tree"], m["parent"])
            elif channel.topic == "/samples" and m["purpose"] == "motion-start":
                # A motion neither end of which is a node: its start, logged as a sample.
                attempts += 1
            elif channel.topic == "/edges":
                # An edge placed unchecked (contract 2.4) is no motion check.
                attempts += not m.get("unchecked", False)
                if m["added"]:
                    added.append((m["from"], m["to"]))
            elif channel.topic == "/edges/checked":
                attempts += 1
                if not m["valid"]:
                    added.remove((m["from"], m["to"]) if (m["from"], m["to"]) in added
                                 else (m["to"], m["from"]))
            elif channel.topic == "/nodes/removed":
                removed.add(m["node"])
            elif channel.topic == "/run/end":
                end = m
    # Removed nodes leave with their edges; the others are renumbered densely, in order.
    keep = sorted(n for n in nodes if n not in removed)
    new = {n: i for i, n in enumerate(keep)}
    nodes = {new[n]: (q, t, new.get(p)) for n, (q, t, p) in nodes.items() if n in new}
    added = [(new[a], new[b]) for a, b in added if a in new and b in new]
    return nodes, added, attempts, end


def components(n, pairs):
    """Connected components of vertices 0..n-1 joined by `pairs`."""
    up = list(range(n))

    def find(a):
        while up[a] != a:
            up[a] = up[up[a]]
            a = up[a]
        return a
    for a, b in pairs:
        up[find(a)] = find(b)
    return len({find(a) for a in range(n)})


def against_ompl(planner, log, dump, exact):
    """The log checked against OMPL's PlannerData (`dump`); returns what differs (empty if
    nothing), asserting that nothing does when `exact`."""
    nodes, added, attempts, end = read_log(log)
    configs = [tuple(v) for v in dump["vertices"]]
    index = {}
    for q in configs:
        index.setdefault(q, len(index))
    ompl_edges = {frozenset((index[configs[i]], index[configs[j]])) for i, j in dump["edges"]
                  if index[configs[i]] != index[configs[j]]}
    of = {n: index.get(q) for n, (q, _, _) in nodes.items()}
    log_edges = {frozenset((of[a], of[b])) for a, b in added}
    parents = [(n, p) for n, (_, _, p) in nodes.items() if p is not None]
    diff = {}
    if len(nodes) != len(index) or None in of.values():
        diff["nodes"] = (len(nodes), len(index))
    if log_edges != ompl_edges:
        diff["edges"] = (len(log_edges - ompl_edges), len(ompl_edges - log_edges))
    bad_parents = sum(frozenset((of[n], of[p])) not in ompl_edges for n, p in parents)
    if bad_parents:
        diff["parents not OMPL's edges"] = bad_parents
    ours, theirs = components(len(nodes), added), components(len(index), ompl_edges)
    if ours != theirs:
        diff["components"] = (ours, theirs)
    if attempts != dump["motion_checks"]:
        diff["motion checks"] = (attempts, dump["motion_checks"])
    # OMPL's solve time, or the last check's if solve checked after its own clock stopped.
    if not 0 <= end["time"]["total_ns"] - int(dump["seconds"] * 1e9) <= 0.01 * dump["seconds"] * 1e9:
        diff["time"] = (end["time"]["total_ns"], dump["seconds"])
    trees = {t for _, t, _ in nodes.values()}
    roots = sum(p is None for _, _, p in nodes.values())
    if trees != {None} and len(trees) != roots:
        diff["trees"] = (len(trees), roots)
    if exact:
        assert not diff, f"{planner}: the log differs from OMPL's graph: {diff}"
    return diff
