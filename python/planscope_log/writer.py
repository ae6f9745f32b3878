"""Writes a planscope log (MCAP, JSON messages) from any planner written in Python.

The message schemas, topics and version come from the repository's ``schemas/`` folder (the
Rust crate generates them; nothing here is copied by hand), and every message is validated
against its schema before it is written, so a log this writer finishes is one
``planscope analyze`` reads. The writer also keeps the analyzer's invariants (node ids count up
from 0, edges and growth name nodes already added, an added edge succeeded) and raises
:class:`LogError` naming the call that broke one.
"""

import datetime
import functools
import hashlib
import json
import math
import numbers
import operator
import os
import signal
import threading
import time
from pathlib import Path

import fastjsonschema
from mcap.writer import CompressionType, Writer as McapWriter


def _integer(x):
    """``x`` as a Python int when it is an integer of any kind (numpy's too), ``None`` for
    ``None``; anything else is returned as it is, for the schema to refuse."""
    if x is None or isinstance(x, bool):
        return x
    try:
        return operator.index(x)
    except TypeError:
        return x


class LogError(ValueError):
    """A message that would make the log unreadable to planscope."""


class Interrupted(Exception):
    """Raised in the planner's thread by SIGTERM or SIGHUP while a :class:`Writer` is open; the
    ``with`` block then finishes the log as ``interrupted`` and goes on after it."""


#: Event calls in progress (their records and counts are not whole until the count is back to
#: 0), and a signal that arrived during one, raised once it is.
_SIGNALS = {"writing": 0, "pending": None}


def _whole(method):
    """An event call that SIGTERM/SIGHUP do not cut: a record is written in several steps,
    and a signal raised between two of them left half a record in the chunk (the log corrupt
    where /run/end followed it), or a record without the counts `/run/end` gives. A signal
    that comes during the call is raised when it returns."""
    @functools.wraps(method)
    def call(self, *args, **kwargs):
        _SIGNALS["writing"] += 1
        try:
            result = method(self, *args, **kwargs)
        finally:
            _SIGNALS["writing"] -= 1
        signum = _SIGNALS["pending"]
        if signum is not None and not _SIGNALS["writing"] and not self._closed:
            _SIGNALS["pending"] = None
            raise Interrupted(f"signal {signum}")
        return result
    return call


#: The most coordinates a configuration may have (planscope's reader refuses more).
MAX_DOF = 4096
#: Seconds between chunk flushes: a killed planner loses at most this much of its log.
FLUSH_SECONDS = 1.0
#: Messages between chunk flushes, whatever the time (the Rust recorder's chunk size).
FLUSH_MESSAGES = 4096

_INT_RANGES = {"uint64": (0, 2**64 - 1), "uint32": (0, 2**32 - 1), "uint16": (0, 2**16 - 1),
               "uint8": (0, 255), "int64": (-2**63, 2**63 - 1), "int32": (-2**31, 2**31 - 1)}


def _with_ranges(schema):
    """`schema` with each integer format (schemars writes `uint64`, `uint32`...) as the bounds
    the Rust reader enforces: JSON Schema applies formats to strings only, so a validator may
    ignore them on numbers. (Non-finite doubles never reach the schema: JSON has no NaN, and
    `json.dumps(allow_nan=False)` refuses them.)"""
    if isinstance(schema, list):
        return [_with_ranges(x) for x in schema]
    if not isinstance(schema, dict):
        return schema
    out = {k: _with_ranges(v) for k, v in schema.items()}
    lo_hi = _INT_RANGES.get(out.get("format"))
    if lo_hi:
        lo, hi = lo_hi
        out["minimum"] = max(out.get("minimum", lo), lo)
        out["maximum"] = min(out.get("maximum", hi), hi)
    return out


def compile_schema(schema):
    """A validator for one topic's JSON Schema, compiled once (fastjsonschema: a few
    microseconds a message, where jsonschema's interpreter took over a hundred): a function of
    the message that raises :class:`LogError` with the first problem found."""
    check = fastjsonschema.compile(_with_ranges(schema))

    def validate(msg):
        try:
            check(msg)
        except fastjsonschema.JsonSchemaException as e:
            raise LogError(e.message) from None

    return validate


def schema_dir():
    """Where the contract lives: ``$PLANSCOPE_SCHEMAS``, else the copy an installed package
    carries (``pip install ./python`` bundles it), else the repository's ``schemas/``."""
    env = os.environ.get("PLANSCOPE_SCHEMAS")
    if env:
        return Path(env)
    bundled = Path(__file__).resolve().parent / "schemas"
    if (bundled / "contract.json").is_file():
        return bundled
    return Path(__file__).resolve().parents[2] / "schemas"


def load_contract(root=None):
    """The contract (``contract.json``) and each topic's schema text, from ``root``."""
    root = Path(root) if root else schema_dir()
    try:
        contract = json.loads((root / "contract.json").read_text())
        schemas = {t["topic"]: (t["schema"], (root / "schemas" / t["file"]).read_bytes())
                   for t in contract["topics"]}
    except (OSError, KeyError, ValueError) as e:
        raise LogError(f"{root}: not planscope's schemas folder ({e}); set PLANSCOPE_SCHEMAS")
    return contract, schemas


class Writer:
    """One run's log. Use as a context manager; :meth:`close` writes ``/run/end``.

    ``problem`` is the planscope problem file the planner ran on (TOML), embedded in the log;
    ``space`` its :class:`planscope_log.Space`. ``params`` are the planner's parameters as
    recorded (numbers). ``expansion_step`` is a tree planner's step in the metric, if it has one
    (the analyzer then defaults node expansion to p = 1 and sizes coverage regions by it).
    ``extra_files`` maps names to bytes for meshes the problem file names; ``name`` is the
    problem's name (default: the TOML's ``name``, else the file's stem).
    """

    def __init__(self, path, problem, space, planner, params=None, seed=0,
                 resolution=None, expansion_step=None, goal_region=None, extra_files=None,
                 name=None, software=("planscope_log", "0.1.0")):
        self.contract, schemas = load_contract()
        _check_space(space)
        problem = Path(problem)
        data = problem.read_bytes()
        if resolution is None:
            import tomllib
            resolution = tomllib.loads(data.decode()).get("local_planner", {}).get(
                "resolution", 0.05)
        self.space = space
        # Checked on every configuration: computed once.
        self._coords = space.coords
        self.counts = dict(iterations=0, samples=0, nodes=0, edges=0, edges_added=0, growth=0,
                           queries=0, checks=0)
        self._validators = {}
        self._channels = {}
        self._seq = 0
        self._t0 = time.monotonic_ns()
        self._tree_mode = None
        # The graph as it stands, for lazy planners' checks and removals (contract 2.4).
        self._adj = {}
        self._unchecked = set()
        self._removed = set()
        self._closed = False
        self._file = open(path, "wb")
        self._w = McapWriter(self._file, compression=CompressionType.ZSTD)
        self._flushed_at = (time.monotonic(), 0)
        self._w.start(profile=self.contract["profile"], library=f"{software[0]} {software[1]}")
        for topic, (schema_name, text) in schemas.items():
            doc = json.loads(text)
            self._validators[topic] = compile_schema(doc)
            sid = self._w.register_schema(name=schema_name,
                                          encoding=self.contract["schema_encoding"],
                                          data=text)
            self._channels[topic] = self._w.register_channel(
                topic=topic, message_encoding=self.contract["message_encoding"], schema_id=sid)
        prefix = self.contract["problem_attachment_prefix"]
        started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
        self._started_ns = time.time_ns()
        name = name or _problem_name(data, problem)
        #: Written in ``/run/end`` when the ``with`` block ends normally.
        self.stop_reason = "nodes"
        #: The run's time in ``/run/end`` (nanoseconds); ``None``: the time the writer was open.
        self.total_ns = None
        self._last_ns = 0
        start = {
            "schema_version": self.contract["schema_version"],
            "planner": {"name": planner, "params": dict(sorted((params or {}).items())),
                        "expansion_step": expansion_step},
            "problem": {"name": name, "sha256": hashlib.sha256(data).hexdigest(),
                        "attachment": prefix + problem.name, "dof": space.dof(),
                        "dof_names": space.names(), "bounds": space.bounds(),
                        "weights": space.weights()},
            "seed": int(seed),
            "local_planner": {"name": "straight-line", "resolution": float(resolution)},
            "distance": {"metric": space.metric, "translation_weight": space.translation_weight,
                         "rotation_weight": space.rotation_weight},
            "software": {"name": software[0], "version": software[1]},
            "clock": "wall",
            "started_at": started,
            "goal_region": goal_region,
            "switch": None,
        }
        self._w.add_metadata(self.contract["metadata_name"], {
            "clock": "wall", "planner": planner, "problem": name, "seed": str(int(seed)),
            "schema_version": self.contract["schema_version"],
            "software": f"{software[0]} {software[1]}", "started_at": started})
        for fname, blob in [(problem.name, data)] + sorted((extra_files or {}).items()):
            self._w.add_attachment(log_time=0, create_time=self._started_ns,
                                   name=prefix + fname, media_type=_media_type(fname),
                                   data=blob)
        self._emit("/run/start", start, 0)
        # The run's description and its problem reach the file before planning starts.
        self._flush()
        self._previous_handlers = _install_handlers()

    # -- events ---------------------------------------------------------------------------

    @_whole
    def sample(self, config, valid, purpose="node", checks=1, iteration=None, at_ns=None):
        """A configuration the planner drew and checked; returns its sample id.

        Every event method takes ``at_ns``: when the planner made the event, in nanoseconds
        since the run started (default: now). A bridge that writes after planning (the OMPL
        bridge) passes the times it took while the planner ran, so the log's timeline is the
        planner's, not the writer's; times may not go backwards."""
        sid = self.counts["samples"]
        self._config(config, "sample")
        self._emit("/samples", {"id": sid, "iteration": self._it(iteration),
                                "config": list(map(float, config)), "valid": bool(valid),
                                "purpose": purpose, "checks": int(checks)}, at_ns)
        self.counts["samples"] += 1
        self.counts["checks"] += int(checks)
        return sid

    @_whole
    def node(self, config, sample=None, tree=None, parent=None, iteration=None, at_ns=None):
        """A roadmap node (``tree=None``) or a tree node; returns its node id."""
        nid = self.counts["nodes"]
        self._config(config, "node")
        if self._tree_mode is None:
            self._tree_mode = tree is not None
        elif self._tree_mode != (tree is not None):
            raise LogError(f"node {nid}: every node of a log names a tree, or none does")
        if parent is not None:
            parent = self._known(parent, f"node {nid}'s parent")
        self._emit("/nodes", {"node": nid, "sample": _integer(sample),
                              "iteration": self._it(iteration),
                              "config": list(map(float, config)), "tree": _integer(tree),
                              "parent": parent}, at_ns)
        self.counts["nodes"] += 1
        return nid

    @_whole
    def edge(self, frm, to=None, success=False, added=False, checks=1, length=None,
             target=None, purpose="connect", iteration=None, at_ns=None, unchecked=False):
        """One local-planner call from node ``frm`` to node ``to`` (or to ``target``).

        ``unchecked=True``: a lazy planner placed the edge without checking its motion (it is
        then added, with no checks); :meth:`edge_checked` may check it later."""
        frm = self._known(frm, "edge 'from'")
        if to is not None:
            to = self._known(to, "edge 'to'")
        elif added:
            raise LogError("an added edge needs a 'to' node")
        if added and not success:
            raise LogError("an edge cannot be added when its motion failed")
        if length is None:
            raise LogError("edge length: give the motion's length in the space's metric")
        if unchecked and (to is None or int(checks) != 0):
            raise LogError("an unchecked edge joins two nodes and spends no checks")
        msg = {"from": frm, "to": to,
               "target": None if target is None else list(map(float, target)),
               "success": bool(success or unchecked), "added": bool(added or unchecked),
               "checks": int(checks), "length": float(length),
               "iteration": self._it(iteration), "purpose": purpose}
        if unchecked:
            msg["unchecked"] = True
        self._emit("/edges", msg, at_ns)
        self.counts["edges"] += 1
        self.counts["edges_added"] += bool(added or unchecked)
        self.counts["checks"] += int(checks)
        if added or unchecked:
            self._adj.setdefault(frm, set()).add(to)
            self._adj.setdefault(to, set()).add(frm)
        if unchecked:
            self._unchecked.add(frozenset((frm, to)))

    @_whole
    def edge_checked(self, frm, to, valid, checks, purpose="path", iteration=None, at_ns=None):
        """A lazy planner's check of the unchecked edge ``frm``-``to``; an invalid one leaves
        the graph (contract 2.4)."""
        frm = self._known(frm, "checked edge 'from'")
        to = self._known(to, "checked edge 'to'")
        key = frozenset((frm, to))
        if key not in self._unchecked:
            raise LogError(f"edge {frm}-{to} is checked, but no unchecked edge joins them")
        self._emit("/edges/checked", {"from": frm, "to": to, "valid": bool(valid),
                                      "checks": int(checks), "iteration": self._it(iteration),
                                      "purpose": purpose}, at_ns)
        self.counts["checks"] += int(checks)
        if not valid:
            self._unchecked.discard(key)
            self._adj.get(frm, set()).discard(to)
            self._adj.get(to, set()).discard(frm)
            self.counts["edges_added"] -= 1

    @_whole
    def node_removed(self, node, checks=1, purpose="invalid", iteration=None, at_ns=None):
        """Takes ``node`` out of the graph with its edges (contract 2.4); its id stays."""
        node = self._known(node, "removed node")
        self._emit("/nodes/removed", {"node": node, "checks": int(checks),
                                      "iteration": self._it(iteration), "purpose": purpose},
                   at_ns)
        self.counts["checks"] += int(checks)
        self._removed.add(node)
        for u in self._adj.pop(node, set()):
            self._adj.get(u, set()).discard(node)
            self._unchecked.discard(frozenset((node, u)))
            self.counts["edges_added"] -= 1

    @_whole
    def growth(self, site, target, outcome, step, tree=None, new_node=None, iteration=None,
               at_ns=None):
        """A tree growth attempt from ``site``: outcome ``reached``, ``advanced`` or ``trapped``."""
        site = self._known(site, "growth site")
        if new_node is not None:
            new_node = self._known(new_node, "growth's new node")
        self._emit("/growth", {"site": site, "tree": _integer(tree),
                               "target": list(map(float, target)),
                               "outcome": outcome, "new_node": new_node, "step": float(step),
                               "iteration": self._it(iteration)}, at_ns)
        self.counts["growth"] += 1

    @_whole
    def query(self, name, start, goal, path, length=None, iteration=None, at_ns=None):
        """A witness-query attempt: ``path`` is the node ids found (empty: not solved)."""
        path = [self._known(n, f"query {name}'s path") for n in path]
        self._emit("/queries", {"name": name, "start": list(map(float, start)),
                                "goal": list(map(float, goal)), "solved": bool(path),
                                "path": path,
                                "length": float(length) if path and length is not None else None,
                                "iteration": self._it(iteration),
                                "nodes": self.counts["nodes"]}, at_ns)
        self.counts["queries"] += 1

    def iteration(self):
        """Starts the planner's next iteration and returns its number."""
        self.counts["iterations"] += 1
        return self.counts["iterations"]

    def close(self, stop_reason="nodes", total_ns=None):
        """Writes ``/run/end`` (counts and total time) and the file's summary and footer. If
        ``/run/end`` cannot be written as asked (a bad ``stop_reason``), the log is still
        finished, as ``interrupted``, and the error raised after. ``total_ns`` is the run's
        time (default: the time since the writer opened, or :attr:`total_ns` if set)."""
        if self._closed:
            return
        # A signal from here on only marks the run interrupted: the log is being finished.
        _SIGNALS["writing"] += 1
        try:
            self._finish(stop_reason, total_ns)
        finally:
            _SIGNALS["writing"] -= 1

    def _finish(self, stop_reason, total_ns):
        self._closed = True
        _restore_handlers(self._previous_handlers)
        if _SIGNALS["pending"] is not None:
            # A signal came during the last record: the run was interrupted all the same.
            _SIGNALS["pending"] = None
            stop_reason = "interrupted"
        if total_ns is None:
            total_ns = self.total_ns
        error = None
        total = max(time.monotonic_ns() - self._t0, self._last_ns)
        if total_ns is not None:
            try:
                total = max(self._time(total_ns), self._last_ns)
            except LogError as e:
                # Refused after the events are in: the log is still finished, with the
                # writer's time, and the error raised after.
                error = LogError(f"total_ns: {e}")
        try:
            for reason in (stop_reason, "interrupted"):
                try:
                    self._emit("/run/end", {
                        "stop_reason": reason, "counts": dict(self.counts),
                        "time": {"sampling_ns": None, "connection_ns": None,
                                 "neighbour_ns": None, "total_ns": total}}, total)
                    break
                except LogError as e:
                    error = error or e
        finally:
            self._w.finish()
            self._file.close()
        if error:
            raise error

    def __enter__(self):
        return self

    def __exit__(self, kind, value, tb):
        # A run that raised is still kept, marked interrupted: nothing recorded is lost.
        self.close("interrupted" if kind else self.stop_reason)
        # SIGTERM/SIGHUP end the run, not the program: the log is finished, the script goes on.
        return kind is not None and issubclass(kind, Interrupted)

    # -- checks ---------------------------------------------------------------------------

    def _it(self, iteration):
        return self.counts["iterations"] if iteration is None else int(iteration)


    def _known(self, node, what):
        """``node`` as a Python int (numpy's integers too), if it names an added node."""
        n = _integer(node)
        if isinstance(n, bool) or not isinstance(n, int) or not 0 <= n < self.counts["nodes"]:
            raise LogError(f"{what} names node {node!r}, which was not added")
        if n in self._removed:
            raise LogError(f"{what} names node {n}, which was removed")
        return n

    def _config(self, q, what):
        if len(q) != self._coords:
            raise LogError(f"{what} config has {len(q)} values for {self._coords} coordinates")
        for i, x in enumerate(q):
            if isinstance(x, bool) or not isinstance(x, numbers.Real) or not math.isfinite(x):
                raise LogError(f"{what} config has the non-finite or non-number {x!r} at {i}")

    def _time(self, at_ns):
        """``at_ns`` checked: a whole number of nanoseconds, not before the last event's."""
        t = _integer(at_ns)
        if isinstance(t, bool) or not isinstance(t, int) or not 0 <= t < 2**63:
            raise LogError(f"at_ns {at_ns!r}: give nanoseconds since the run started")
        if t < self._last_ns:
            raise LogError(f"at_ns {t} is before the previous event's {self._last_ns}")
        return t

    def _emit(self, topic, msg, at_ns=None):
        if self._closed and topic != "/run/end":
            raise LogError(f"{topic}: the log is closed")
        t = None if at_ns is None else self._time(at_ns)
        try:
            self._validators[topic](msg)
        except LogError as e:
            raise LogError(f"{topic}: {e}") from None
        try:
            data = json.dumps(msg, allow_nan=False).encode()
        except ValueError as e:
            raise LogError(f"{topic}: {e} (NaN and infinities are not JSON)")
        # The contract's wall clock: log_time is nanoseconds since the run started.
        if t is None:
            t = max(time.monotonic_ns() - self._t0, self._last_ns)
        self._last_ns = t
        self._w.add_message(channel_id=self._channels[topic], log_time=t, publish_time=t,
                            sequence=self._seq, data=data)
        self._seq += 1
        at, seq = self._flushed_at
        if self._seq - seq >= FLUSH_MESSAGES or time.monotonic() - at >= FLUSH_SECONDS:
            self._flush()

    def _flush(self):
        """Writes the chunk in progress to the file (mcap >= 1.2's ``Writer.flush``), so a
        killed planner leaves everything up to its last flush readable."""
        flush = getattr(self._w, "flush", None)
        if flush is not None:
            flush()
        self._file.flush()
        self._flushed_at = (time.monotonic(), self._seq)


def _check_space(space):
    """The contract's value checks on the space, before anything is written."""
    if not 0 < space.dof() <= MAX_DOF or not 0 < space.coords <= MAX_DOF + 1:
        raise LogError(f"space: {space.dof()} DOF (planscope reads 1 to {MAX_DOF})")
    for (lo, hi), name in zip(space.bounds(), space.names()):
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise LogError(f"space: bounds of {name} are [{lo}, {hi}] (need finite low <= high)")
    for w in space.weights():
        if not (math.isfinite(w) and w >= 0):
            raise LogError(f"space: weight {w} (need finite and >= 0)")


def _raise_interrupted(signum, frame):
    if _SIGNALS["writing"]:
        _SIGNALS["pending"] = signum
        return
    raise Interrupted(f"signal {signum}")


def _install_handlers():
    """SIGTERM (Slurm's time limit) and SIGHUP raise :class:`Interrupted` in the planner, which
    finishes the log; only the main thread may set handlers, elsewhere nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    _SIGNALS["pending"] = None
    old = {}
    for sig in (signal.SIGTERM, signal.SIGHUP):
        old[sig] = signal.signal(sig, _raise_interrupted)
    return old


def _restore_handlers(old):
    for sig, handler in old.items():
        signal.signal(sig, handler)


def _problem_name(data, path):
    import tomllib
    try:
        return tomllib.loads(data.decode()).get("name", path.stem)
    except (UnicodeDecodeError, tomllib.TOMLDecodeError):
        return path.stem


def _media_type(name):
    ext = name.rsplit(".", 1)[-1].lower()
    return {"toml": "application/toml", "dae": "model/vnd.collada+xml", "stl": "model/stl",
            "obj": "model/obj"}.get(ext, "text/plain")
