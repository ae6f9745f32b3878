"""OMPL's graph as planscope logs it: the planner's `PlannerData` read once after `solve`, and
the checkers' calls made during `solve` replayed onto it.

Vertices with the same configuration are one node (RRTConnect keeps the state where its trees
meet in both; the goal tree's copy is then the end of the edge that joins them, as planscope's
own RRT-Connect logs it). Trees are the components of OMPL's graph without the edges that join
trees (between vertices OMPL tags differently, or copies of one state), rooted at OMPL's start
vertices (or the problem's start state, for a planner that marks none), then its goal vertices
(likewise), then the lowest-numbered vertex of each remaining component;
a node's parent is its neighbour on the way to the root, which is OMPL's parent whenever the
component is a tree.

Replaying the calls (in the order OMPL made them), a tree vertex becomes a node at the first
successful motion between it and its parent, once the parent is a node; a vertex whose parent
becomes a node only later (RRT*'s rewiring moves a node under a newer one) becomes a node at its
first successful motion from a node, with that node as parent, and is counted in
`Replay.moved_parents`. A motion is logged from the endpoint that is a node (OMPL checks the goal
tree's motions from the new state towards the tree, so that end is the tree's node); a motion
neither end of which is a node is counted in `Replay.unmapped`.
"""


class Graph:
    """OMPL's PlannerData in planscope's terms: canonical vertices, edges, trees, parents."""

    def __init__(self, pd, config, tree, start=None, goal=None):
        n = pd.numVertices()
        self.config = []
        canon = []
        first = {}
        tags = []
        for i in range(n):
            v = pd.getVertex(i)
            q = config(v.getState())
            tags.append(v.getTag())
            canon.append(first.setdefault(q, i))
            self.config.append(q)
        #: OMPL vertex index -> the index of the first vertex at its configuration.
        self.canon = canon
        #: Configuration -> canonical vertex.
        self.vertex = first
        directed = [(i, j) for i in range(n) for j in pd.getEdges(i)]
        #: Undirected edges between canonical vertices (none from a vertex to itself).
        self.edges = {frozenset((canon[i], canon[j])) for i, j in directed if canon[i] != canon[j]}
        self.starts = [canon[pd.getStartIndex(i)] for i in range(pd.numStartVertices())]
        self.goals = [canon[pd.getGoalIndex(i)] for i in range(pd.numGoalVertices())]
        # Planners that mark no start or goal vertex (BFMT*) still hold the problem's states.
        if not self.starts and tuple(start or ()) in first:
            self.starts = [first[tuple(start)]]
        if not self.goals and tuple(goal or ()) in first:
            self.goals = [first[tuple(goal)]]
        self.tree_graph = tree
        #: Canonical vertex -> the canonical parents its copies have (empty for a root).
        self.parents = {}
        #: Canonical vertex -> its tree's index (tree planners only).
        self.tree = {}
        #: OMPL's trees: start trees first, then goal trees, then the rest.
        self.trees = 0
        if tree:
            self._trees(n, directed, tags)

    def _trees(self, n, directed, tags):
        adj = [[] for _ in range(n)]
        # OMPL's bidirectional planners tag their start and goal trees' vertices 1 and 2; a
        # planner using tags otherwise (numbering its vertices) does not name trees by them.
        by_tag = len({t for t in tags if t}) <= 2
        for i, j in directed:
            joins = (by_tag and tags[i] != tags[j] and tags[i] and tags[j]) or \
                self.canon[i] == self.canon[j]
            if not joins:
                adj[i].append(j)
                adj[j].append(i)
        parent = [None] * n
        seen = [False] * n
        roots = [i for i in range(n) if self.canon[i] in self.starts]
        roots += [i for i in range(n) if self.canon[i] in self.goals and i not in roots]
        roots += list(range(n))
        tree_of = [None] * n
        for r in roots:
            if seen[r]:
                continue
            seen[r] = True
            queue = [r]
            for v in queue:
                tree_of[v] = self.trees
                for w in adj[v]:
                    if not seen[w]:
                        seen[w] = True
                        parent[w] = v
                        queue.append(w)
            self.trees += 1
        for i in range(n):
            c = self.canon[i]
            self.tree.setdefault(c, tree_of[i])
            ps = self.parents.setdefault(c, set())
            if parent[i] is not None and self.canon[parent[i]] != c:
                ps.add(self.canon[parent[i]])

    def is_root(self, v):
        """True if canonical vertex `v` has no parent in OMPL's graph."""
        return not self.parents.get(v)


class Replay:
    """The checkers' calls, made into nodes, edges and growths of the log as they happened."""

    def __init__(self, graph):
        self.g = graph
        #: Canonical vertex -> node id, for the vertices logged so far.
        self.node = {}
        self.added = set()
        #: Motions neither end of which is (or becomes) a node.
        self.unmapped = 0
        #: Vertices logged with a parent other than OMPL's (it was not a node yet).
        self.moved_parents = 0
        self._uf = {}

    def find(self, n):
        """Union-find root of node `n` over the added edges."""
        root = n
        while self._uf.get(root, root) != root:
            root = self._uf[root]
        while self._uf.get(n, n) != root:
            self._uf[n], n = root, self._uf[n]
        return root

    def union(self, a, b):
        """Joins the components of nodes `a` and `b`."""
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self._uf[max(ra, rb)] = min(ra, rb)

    def creatable(self, c, other):
        """The parent a tree vertex `c` takes at a successful motion from canonical vertex
        `other`, or None if `c` waits for its own parent's motion."""
        if c in self.node or other not in self.node:
            return None
        ps = self.g.parents.get(c, set())
        if other in ps:
            return other
        if ps and not any(p in self.node for p in ps):
            self.moved_parents += 1
            return other
        return None

    def connected(self):
        """A start node and a goal node are joined by added edges."""
        starts = [self.node[v] for v in self.g.starts if v in self.node]
        goals = [self.node[v] for v in self.g.goals if v in self.node]
        return any(self.find(s) == self.find(g) for s in starts for g in goals)

    def path(self, adjacency):
        """Node ids of a shortest-hop path from a start node to a goal node over `adjacency`
        (node -> neighbours), empty if there is none."""
        starts = [self.node[v] for v in self.g.starts if v in self.node]
        goals = {self.node[v] for v in self.g.goals if v in self.node}
        back = {s: None for s in starts}
        queue = list(starts)
        for v in queue:
            if v in goals:
                out = []
                while v is not None:
                    out.append(v)
                    v = back[v]
                return out[::-1]
            for w in adjacency.get(v, ()):
                if w not in back:
                    back[w] = v
                    queue.append(w)
        return []
