"""OMPL.app problems in Python: the .cfg, the meshes (trimesh on pycollada) under OMPL.app's
conventions (../shared/ompl-resources/NOTES.md: Y-up turn of Z_UP files, the robot's origin at
the mean of the vertices assimp imports, through pyassimp), and FCL (python-fcl) collision.

Written without reading planscope's Rust loader: `tests/fcl_oracle.py` uses it as the
independent collision oracle, and the OMPL bridge (`planscope_ompl`) as the validity checker of
OMPL's planners.
"""
import configparser
import math
import os

import fcl
import numpy as np
import pyassimp
import pyassimp.postprocess as pp
import trimesh

# RigidBodyGeometry::addRobotMesh's flags.
OMPL_APP_FLAGS = (pp.aiProcess_Triangulate | pp.aiProcess_JoinIdenticalVertices
                  | pp.aiProcess_SortByPType | pp.aiProcess_OptimizeGraph
                  | pp.aiProcess_OptimizeMeshes)


def assimp_centre(path):
    """OMPL.app's robot centre: the mean of every vertex of every mesh, in the scene's frame."""
    total, count = np.zeros(3), 0
    with pyassimp.load(path, processing=OMPL_APP_FLAGS) as scene:
        stack = [(scene.rootnode, np.eye(4))]
        while stack:
            node, parent = stack.pop()
            t = parent @ np.asarray(node.transformation, dtype=float)
            for m in node.meshes:
                v = np.asarray(m.vertices, dtype=float)
                total += (v @ t[:3, :3].T + t[:3, 3]).sum(axis=0)
                count += len(v)
            stack.extend((c, t) for c in node.children)
    return total / count


def read_cfg(path):
    # OMPL.app's cfg files may repeat keys in [planner]: keep reading.
    cp = configparser.ConfigParser(strict=False, interpolation=None)
    cp.read(path)
    return cp["problem"]


def load_mesh(path):
    """Vertices and faces of every geometry under the scene's node transforms, turned Y-up as
    assimp turns a Z_UP COLLADA file: (x, y, z) -> (x, z, -y)."""
    scene = trimesh.load(path, force="scene")
    mesh = scene.to_geometry() if hasattr(scene, "to_geometry") else scene.dump(concatenate=True)
    v = np.asarray(mesh.vertices, dtype=float)
    with open(path, encoding="utf-8", errors="replace") as f:
        z_up = "Z_UP" in f.read(4096)
    if z_up:
        v = np.stack([v[:, 0], v[:, 2], -v[:, 1]], axis=1)
    return v, np.asarray(mesh.faces, dtype=np.int64)


class Problem:
    def __init__(self, cfg):
        p = read_cfg(cfg)
        base = os.path.dirname(cfg)
        self.planar = "start.z" not in p and "start.axis.x" not in p
        axes = "xy" if self.planar else "xyz"
        self.bounds = [(float(p[f"volume.min.{a}"]), float(p[f"volume.max.{a}"])) for a in axes]
        robot = os.path.join(base, p["robot"])
        rv, rf = load_mesh(robot)
        # OMPL.app's robot origin (x, y only in 2D).
        centre = assimp_centre(robot)
        if self.planar:
            centre[2] = 0.0
        rv = rv - centre
        ev, ef = load_mesh(os.path.join(base, p["world"]))
        self.robot = self._bvh(rv, rf)
        self.env = fcl.CollisionObject(self._bvh(ev, ef), fcl.Transform())

    @staticmethod
    def _bvh(v, f):
        m = fcl.BVHModel()
        m.beginModel(len(v), len(f))
        m.addSubModel(v, f)
        m.endModel()
        return m

    def transform(self, q):
        if self.planar:
            x, y, th = q
            c, s = math.cos(th), math.sin(th)
            rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            return fcl.Transform(rot, np.array([x, y, 0.0]))
        x, y, z, qx, qy, qz, qw = q
        return fcl.Transform(np.array([qw, qx, qy, qz]), np.array([x, y, z]))

    def check(self, q):
        robot = fcl.CollisionObject(self.robot, self.transform(q))
        req = fcl.CollisionRequest()
        res = fcl.CollisionResult()
        hit = fcl.collide(robot, self.env, req, res) > 0
        if hit:
            return False, 0.0
        dres = fcl.DistanceResult()
        d = fcl.distance(robot, self.env, fcl.DistanceRequest(), dres)
        return True, d

    def random_state(self, rng):
        t = [rng.uniform(lo, hi) for lo, hi in self.bounds]
        if self.planar:
            return t + [rng.uniform(-math.pi, math.pi)]
        # Uniform rotation (Shoemake).
        u1, u2, u3 = rng.random(), rng.random(), rng.random()
        a, b = math.sqrt(1 - u1), math.sqrt(u1)
        quat = [a * math.sin(2 * math.pi * u2), a * math.cos(2 * math.pi * u2),
                b * math.sin(2 * math.pi * u3), b * math.cos(2 * math.pi * u3)]
        return t + quat

    def collides(self, q):
        """Whether the robot at q touches the environment (no distance query)."""
        robot = fcl.CollisionObject(self.robot, self.transform(q))
        return fcl.collide(robot, self.env, fcl.CollisionRequest(), fcl.CollisionResult()) > 0
