"""The design space of `hmpc design` (docs/design.md): the module catalogue,
the genotype the optimisers search, and its decoding into a candidate arm
(modules, home configuration, mounting pose).

A genotype has three parts, as cmaes.CatCMAwM takes them:
  x  continuous: the home angle of each of the dof_max joint slots (rad, in
     +-home range), then the mounting pose: x, y, z (m), roll, pitch, yaw (rad);
  z  integer: the number of active modules (only when dof_min < dof_max);
  c  categorical: per active slot i its type (yaw | elbow), its twist (slot 0
     has none: it only turns the arm about the base axis, which the mounting
     yaw does), and for i < dof_max - 1 the passive module after it (none, or
     one of the catalogue's links and bends) and that module's twist; then the
     end effector (when the catalogue lists more than one).
Slots past the candidate's DoF are ignored, and so is the passive module
after its last active one (the end effector follows it directly).
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import yaml

ACTIVE = ("yaw", "elbow")
PASSIVE = ("link", "bend", "end_effector")
KNOWN = ACTIVE + PASSIVE
# Defaults of the catalogue's optional sections (catalogues/modules.yaml).
DEFAULT_TWISTS = [0.0, 90.0, -90.0, 180.0]
DEFAULT_MOUNT_POSITION = {"x": [-0.2, 0.2], "y": [-0.2, 0.2], "z": [0.0, 0.3]}  # m
DEFAULT_MOUNT_RPY = {"roll": [-90.0, 90.0], "pitch": [-90.0, 90.0], "yaw": [-180.0, 180.0]}  # deg
DEFAULT_HOME_RANGE = 2.0  # rad
POSITION_LIMIT = 2.75  # rad, hmpc's default joint range of a modular arm (docs/modules.md)
MAX_COUNT = 1000  # modules of one kind a catalogue may hold
MAX_BOX = 10.0  # m, largest |coordinate| of the mounting box


class InputError(Exception):
    """Bad input: str() is `FILE:LINE: FIELD: MESSAGE` (LINE 1-based, or omitted)."""

    def __init__(self, file, field, message, line=None):
        self.file, self.field, self.message, self.line = str(file), field, message, line
        where = f"{self.file}:{line}" if line else self.file
        super().__init__(f"{where}: {field}: {message}")


def _closest(word, options):
    best, dist = None, 99
    for o in options:
        d = _edit_distance(str(word), o)
        if d < dist:
            best, dist = o, d
    return best if dist <= 3 else None


def _edit_distance(a, b):
    prev = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        cur = [i]
        for j, cb in enumerate(b, 1):
            cur.append(min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ca != cb)))
        prev = cur
    return prev[-1]


class _Reader:
    """Typed access to a composed YAML node tree, failing with file, line and field."""

    def __init__(self, path):
        self.path = path

    def fail(self, field, message, node=None):
        raise InputError(self.path, field, message, node.start_mark.line + 1 if node else None)

    def mapping(self, node, field, allowed):
        if not isinstance(node, yaml.MappingNode):
            self.fail(field, "expected a mapping", node)
        out = {}
        for k, v in node.value:
            key = k.value if isinstance(k, yaml.ScalarNode) else None
            name = f"{field}.{key}" if field else str(key)
            if key not in allowed:
                hint = _closest(key, allowed)
                self.fail(name, "unknown key" + (f" (did you mean '{hint}'?)" if hint else "")
                          + "; allowed: " + ", ".join(allowed), k)
            if key in out:
                self.fail(name, "duplicate key", k)
            out[key] = v
        return out

    def number(self, node, field, lo=-math.inf, hi=math.inf, integer=False):
        if not isinstance(node, yaml.ScalarNode):
            self.fail(field, "expected a number", node)
        try:
            v = yaml.SafeLoader("").construct_object(node, deep=True)
        except (yaml.YAMLError, ValueError):
            v = None
        if isinstance(v, str) and node.style is None:
            try:  # YAML 1.2 numbers PyYAML's 1.1 resolver reads as text (1e9)
                v = float(v)
                v = int(v) if v.is_integer() and "." not in node.value and "e" not in node.value.lower() else v
            except ValueError:
                pass
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(field, f"expected a number, got '{node.value}'", node)
        if not math.isfinite(v):
            self.fail(field, f"must be finite, got '{node.value}'", node)
        if integer and (not float(v).is_integer()):
            self.fail(field, f"must be a whole number, got {node.value}", node)
        if not lo <= v <= hi:
            self.fail(field, f"must be in [{lo:g}, {hi:g}], got {node.value}", node)
        return int(v) if integer else float(v)

    def sequence(self, node, field):
        if not isinstance(node, yaml.SequenceNode):
            self.fail(field, "expected a list", node)
        return node.value

    def interval(self, node, field, lo, hi):
        items = self.sequence(node, field)
        if len(items) != 2:
            self.fail(field, f"expected [lower, upper], got {len(items)} numbers", node)
        a = self.number(items[0], f"{field}[0]", lo, hi)
        b = self.number(items[1], f"{field}[1]", lo, hi)
        if a > b:
            self.fail(field, f"lower {a:g} is above upper {b:g}", node)
        return [a, b]

    def string(self, node, field):
        if not isinstance(node, yaml.ScalarNode) or not node.value:
            self.fail(field, "expected a non-empty string", node)
        return node.value


@dataclasses.dataclass(frozen=True)
class Kind:
    """One entry of the catalogue: a module type with its parameter."""
    type: str          # yaw | elbow | link | bend | end_effector
    param: float       # link/end_effector length (m), bend angle (deg); 0 for active modules
    count: int         # how many the catalogue holds
    mass: float        # kg
    cost: float        # catalogue units

    @property
    def key(self):
        return (self.type, self.param)

    def label(self):
        if self.type in ACTIVE:
            return self.type
        unit = "deg" if self.type == "bend" else "m"
        return f"{self.type} {self.param:g} {unit}"


@dataclasses.dataclass
class Catalogue:
    path: str
    name: str
    kinds: list            # [Kind], file order
    twists: list           # deg
    mount_position: dict   # {"x": [lo, hi], ...}, m
    mount_rpy: dict        # {"roll": [lo, hi], ...}, deg
    home_range: float      # rad

    def kind(self, type_, param=0.0):
        for k in self.kinds:
            if k.type == type_ and math.isclose(k.param, param, abs_tol=1e-9):
                return k
        return None

    def of_type(self, type_):
        return [k for k in self.kinds if k.type == type_]

    def passives(self):
        """The passive modules that may follow an active one: links, then bends."""
        return self.of_type("link") + self.of_type("bend")


def load_catalogue(path) -> Catalogue:
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise InputError(path, "file", "does not exist")
    except IsADirectoryError:
        raise InputError(path, "file", "is a directory")
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(path, "file", f"cannot be read: {e}")
    r = _Reader(path)
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        raise InputError(path, "yaml", f"malformed YAML: {getattr(e, 'problem', e)}",
                         mark.line + 1 if mark else None)
    if root is None:
        raise InputError(path, "yaml", "empty file; expected a catalogue mapping")
    top = r.mapping(root, "", ["name", "modules", "twists", "mounting", "home"])
    if "modules" not in top:
        r.fail("modules", "missing required key 'modules'", root)
    name = r.string(top["name"], "name") if "name" in top else path.stem
    mods = r.mapping(top["modules"], "modules", list(KNOWN))
    kinds = []
    for t in ACTIVE:
        if t in mods:
            f = f"modules.{t}"
            m = r.mapping(mods[t], f, ["count", "mass", "cost"])
            for req in ("count", "mass", "cost"):
                if req not in m:
                    r.fail(f, f"missing required key '{req}'", mods[t])
            kinds.append(Kind(t, 0.0, r.number(m["count"], f + ".count", 0, MAX_COUNT, True),
                              r.number(m["mass"], f + ".mass", 0, 1e3),
                              r.number(m["cost"], f + ".cost", 0, 1e9)))
    for t in PASSIVE:
        if t not in mods:
            continue
        pname = "angle" if t == "bend" else "length"
        entries = r.sequence(mods[t], f"modules.{t}")
        seen = {}
        for i, e in enumerate(entries):
            f = f"modules.{t}[{i}]"
            m = r.mapping(e, f, [pname, "count", "mass", "cost"])
            for req in (pname, "count", "mass", "cost"):
                if req not in m:
                    r.fail(f, f"missing required key '{req}'", e)
            if t == "bend":
                p = r.number(m[pname], f + ".angle", -179, 179)
            elif t == "link":
                p = r.number(m[pname], f + ".length", 1e-3, 2.0)
                if p <= 0:
                    r.fail(f + ".length", "must be > 0", m[pname])
            else:
                p = r.number(m[pname], f + ".length", 0, 2.0)
            if p in seen:
                r.fail(f + "." + pname, f"{p:g} is already {seen[p]}", m[pname])
            seen[p] = f
            kinds.append(Kind(t, p, r.number(m["count"], f + ".count", 0, MAX_COUNT, True),
                              r.number(m["mass"], f + ".mass", 0, 1e3),
                              r.number(m["cost"], f + ".cost", 0, 1e9)))
    cat = Catalogue(str(path), name, kinds, list(DEFAULT_TWISTS), dict(DEFAULT_MOUNT_POSITION),
                    dict(DEFAULT_MOUNT_RPY), DEFAULT_HOME_RANGE)
    if not any(k.count > 0 for k in kinds if k.type in ACTIVE):
        r.fail("modules", "no active module (yaw or elbow) with a count above 0", top["modules"])
    ees = [k for k in cat.of_type("end_effector") if k.count > 0]
    if "end_effector" in mods and not ees:
        r.fail("modules.end_effector", "no end effector with a count above 0", mods["end_effector"])
    if "twists" in top:
        tw = [r.number(n, f"twists[{i}]", -360, 360) for i, n in enumerate(r.sequence(top["twists"], "twists"))]
        if not tw:
            r.fail("twists", "must list at least one twist (deg)", top["twists"])
        if len(set(tw)) != len(tw):
            r.fail("twists", "lists a twist twice", top["twists"])
        cat.twists = tw
    if "mounting" in top:
        mnt = r.mapping(top["mounting"], "mounting", ["position", "rpy"])
        if "position" in mnt:
            pos = r.mapping(mnt["position"], "mounting.position", ["x", "y", "z"])
            for k, n in pos.items():
                cat.mount_position[k] = r.interval(n, f"mounting.position.{k}", -MAX_BOX, MAX_BOX)
        if "rpy" in mnt:
            rpy = r.mapping(mnt["rpy"], "mounting.rpy", ["roll", "pitch", "yaw"])
            for k, n in rpy.items():
                cat.mount_rpy[k] = r.interval(n, f"mounting.rpy.{k}", -180, 180)
    if "home" in top:
        h = r.mapping(top["home"], "home", ["range"])
        if "range" in h:
            cat.home_range = r.number(h["range"], "home.range", 0, POSITION_LIMIT)
            if cat.home_range <= 0:
                r.fail("home.range", "must be > 0 rad", h["range"])
    return cat


@dataclasses.dataclass
class Candidate:
    """A decoded genotype: the arm to build and score."""
    modules: list        # [(type, param, twist_deg)], base to end effector
    home: list           # rad, one per active module
    mount_xyz: list      # m, world
    mount_rpy: list      # rad, R = Rz(yaw) Ry(pitch) Rx(roll)

    @property
    def dof(self):
        return sum(1 for m in self.modules if m[0] in ACTIVE)

    def describe(self):
        """Compact chain text, as hmpc's describe_modules: "Y E@90 L0.2 B45@-90 EE0.189"."""
        short = {"yaw": "Y", "elbow": "E", "link": "L", "bend": "B", "end_effector": "EE"}
        parts = []
        for t, p, tw in self.modules:
            s = short[t] + (f"{p:g}" if t in PASSIVE else "")
            parts.append(s + (f"@{tw:g}" if tw else ""))
        return " ".join(parts)

    def modules_yaml(self):
        """The chain as a robot YAML `modules:` flow list (docs/modules.md, long form)."""
        out = []
        for t, p, tw in self.modules:
            s = f"{{type: {t}"
            if tw:
                s += f", twist: {tw:g}"
            if t in ("link", "end_effector"):
                s += f", length: {p:.17g}"
            if t == "bend":
                s += f", angle: {p:.17g}"
            out.append(s + "}")
        return "[" + ", ".join(out) + "]"

    def usage(self):
        """{(type, param): count} of the catalogue entries this arm uses."""
        u = {}
        for t, p, _ in self.modules:
            key = (t, 0.0 if t in ACTIVE else p)
            u[key] = u.get(key, 0) + 1
        return u


class Space:
    """The genotype of a catalogue and a DoF range (module docstring)."""

    def __init__(self, cat: Catalogue, dof_min: int, dof_max: int):
        self.cat, self.dof_min, self.dof_max = cat, dof_min, dof_max
        self.active = [k for k in cat.kinds if k.type in ACTIVE]  # every active type, even count 0
        self.passive = cat.passives()
        self.ees = cat.of_type("end_effector")
        h = cat.home_range
        self.x_space = [[-h, h]] * dof_max
        for k in ("x", "y", "z"):
            self.x_space.append(list(cat.mount_position[k]))
        for k in ("roll", "pitch", "yaw"):
            self.x_space.append([math.radians(v) for v in cat.mount_rpy[k]])
        self.z_space = [list(range(dof_min, dof_max + 1))] if dof_max > dof_min else []
        # Categorical variables: (what, slot, number of categories); one of a
        # single category is no variable (fixed), CatCMAwM needs >= 2.
        self.c_vars = []
        for i in range(dof_max):
            self.c_vars.append(("type", i, len(self.active)))
            if i > 0:
                self.c_vars.append(("twist", i, len(cat.twists)))
            if i < dof_max - 1:
                self.c_vars.append(("passive", i, 1 + len(self.passive)))
                self.c_vars.append(("passive_twist", i, len(cat.twists)))
        self.c_vars.append(("end_effector", 0, max(1, len(self.ees))))
        self.c_free = [v for v in self.c_vars if v[2] > 1]

    @property
    def c_space(self):
        return [v[2] for v in self.c_free]

    def sample(self, rng: np.random.Generator):
        """A uniform random genotype (x, z, c) of the space: the random-search baseline."""
        x = np.array([rng.uniform(lo, hi) for lo, hi in self.x_space])
        z = np.array([rng.choice(zs) for zs in self.z_space], dtype=float)
        c = np.array([rng.integers(n) for n in self.c_space], dtype=int)
        return x, z, c

    def decode(self, x, z, c) -> Candidate:
        """The candidate of genotype (x continuous, z integers, c category indices)."""
        x = np.asarray(x, dtype=float)
        n = int(round(z[0])) if self.z_space else self.dof_min
        cats = {}
        for (what, slot, _), v in zip(self.c_free, c):
            cats[(what, slot)] = int(v)
        get = lambda what, slot: cats.get((what, slot), 0)  # noqa: E731
        twists = self.cat.twists
        modules = []
        for i in range(n):
            a = self.active[get("type", i)]
            modules.append((a.type, 0.0, 0.0 if i == 0 else float(twists[get("twist", i)])))
            if i < n - 1:
                p = get("passive", i)
                if p > 0:
                    k = self.passive[p - 1]
                    modules.append((k.type, k.param, float(twists[get("passive_twist", i)])))
        if self.ees:
            e = self.ees[get("end_effector", 0)]
            modules.append(("end_effector", e.param, 0.0))
        home = [float(v) for v in x[:n]]
        m = x[self.dof_max:]
        return Candidate(modules, home, [float(v) for v in m[:3]], [float(v) for v in m[3:6]])

    def over_catalogue(self, cand: Candidate):
        """Why `cand` cannot be built from the catalogue ("" when it can)."""
        for (t, p), used in sorted(cand.usage().items()):
            k = self.cat.kind(t, p)
            have = k.count if k else 0
            if used > have:
                label = k.label() if k else t
                return f"needs {used} x {label}, the catalogue holds {have}"
        return ""

    def totals(self, cand: Candidate):
        """(module count, mass kg, cost) of the candidate from the catalogue."""
        mass = cost = 0.0
        for (t, p), used in cand.usage().items():
            k = self.cat.kind(t, p)
            if k:
                mass += used * k.mass
                cost += used * k.cost
        return len(cand.modules), mass, cost
