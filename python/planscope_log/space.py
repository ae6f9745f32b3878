"""A configuration space laid out as planscope lays it out, with planscope's distance.

The analyzer rebuilds the C-space of a log from ``/run/start``'s coordinate names and bounds
(``CSpace::from_layout``), so a log written here must use the same layout: translation ``x``,
``y`` (``z``), then ``theta`` (SO(2)) or ``qx qy qz qw`` (SO(3), a unit quaternion), then joints
``j1 j2 ...``. Edge lengths in the log should be :meth:`Space.distance`, the metric the
analyzer uses for coverage and the offline tests.
"""

import math
import tomllib

ROTATIONS = ("none", "so2", "so3")


class Space:
    """Translation bounds, a base rotation and joint limits, with planscope's metric."""

    def __init__(self, translation, rotation="none", joints=(), translation_weight=0.5,
                 rotation_weight=0.5, metric="scaled-euclidean"):
        if len(translation) not in (2, 3):
            raise ValueError(f"translation: 2 or 3 [low, high] pairs, got {len(translation)}")
        if rotation not in ROTATIONS:
            raise ValueError(f"rotation: one of {', '.join(ROTATIONS)}, got {rotation!r}")
        if metric not in ("scaled-euclidean", "euclidean"):
            raise ValueError(f"metric: scaled-euclidean or euclidean, got {metric!r}")
        for lo, hi in list(translation) + list(joints):
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"bounds [{lo}, {hi}]: need finite low < high")
        self.translation = [tuple(map(float, b)) for b in translation]
        self.rotation = rotation
        self.joints = [tuple(map(float, b)) for b in joints]
        if metric == "euclidean":
            translation_weight, rotation_weight = 1.0, 1.0
        self.metric = metric
        self.translation_weight = float(translation_weight)
        self.rotation_weight = float(rotation_weight)

    @classmethod
    def from_toml(cls, path):
        """The space of a planscope problem file for a free-flying robot (no joints)."""
        with open(path, "rb") as f:
            spec = tomllib.load(f)
        axes = ["x", "y", "z"][: int(spec.get("workspace", 3))]
        bounds = spec.get("bounds", {})
        missing = [a for a in axes if a not in bounds]
        if missing:
            raise ValueError(f"{path}: [bounds] has no {', '.join(missing)}")
        if spec.get("robot", {}).get("joints"):
            raise ValueError(f"{path}: a robot with joints: build Space(...) with its joint limits")
        d = spec.get("distance", {})
        return cls([bounds[a] for a in axes], spec.get("rotation", "none"),
                   translation_weight=d.get("translation_weight", 0.5),
                   rotation_weight=d.get("rotation_weight", 0.5),
                   metric=d.get("metric", "scaled-euclidean"))

    @property
    def coords(self):
        """Coordinates of a configuration vector."""
        return len(self.names())

    def names(self):
        """Coordinate names, as ``/run/start``'s ``dof_names``."""
        n = ["x", "y", "z"][: len(self.translation)]
        n += {"none": [], "so2": ["theta"], "so3": ["qx", "qy", "qz", "qw"]}[self.rotation]
        return n + [f"j{i}" for i in range(1, len(self.joints) + 1)]

    def bounds(self):
        """``[low, high]`` per coordinate."""
        rot = {"none": [], "so2": [(-math.pi, math.pi)], "so3": [(-1.0, 1.0)] * 4}[self.rotation]
        return [list(b) for b in self.translation + rot + self.joints]

    def dof(self):
        """Degrees of freedom (a quaternion counts 3)."""
        return len(self.translation) + {"none": 0, "so2": 1, "so3": 3}[self.rotation] + len(
            self.joints)

    def weights(self):
        """Distance weight per coordinate."""
        t = len(self.translation)
        return [self.translation_weight if i < t else self.rotation_weight
                for i in range(self.coords)]

    def distance(self, a, b):
        """planscope's distance: sqrt(wt |dt|^2 + wr (angle^2 + |djoints|^2))."""
        t = len(self.translation)
        dt = sum((a[i] - b[i]) ** 2 for i in range(t))
        dr = 0.0
        j = t
        if self.rotation == "so2":
            d = (a[t] - b[t] + math.pi) % (2 * math.pi) - math.pi
            dr += d * d
            j = t + 1
        elif self.rotation == "so3":
            dot = sum(x * y for x, y in zip(a[t:t + 4], b[t:t + 4]))
            dr += (2 * math.acos(min(1.0, abs(dot)))) ** 2
            j = t + 4
        dr += sum((a[i] - b[i]) ** 2 for i in range(j, len(a)))
        return math.sqrt(self.translation_weight * dt + self.rotation_weight * dr)

    def diagonal(self):
        """Length of the translation bounds' diagonal (tree planners' step unit)."""
        return math.sqrt(sum((hi - lo) ** 2 for lo, hi in self.translation))
