"""The launcher's configuration model: what a profile declares.

A profile is a Python module in launch_py/profiles/ (or any file given by path) that defines

    PROFILE = Profile(name="sim", doc="one line", args=[Arg(...), ...], build=build)

where `build(args) -> list[Node]` receives the resolved profile arguments (a SimpleNamespace).
Nodes, their readiness checks and their dependencies are plain data; launch_py.runner runs them.
"""
from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import yaml

from sar_common.params import ParamError, ParamSchema

REPO = Path(__file__).resolve().parents[1]
NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


class ProfileError(ValueError):
    """A profile, its arguments or its nodes' parameters are invalid; nothing was started."""


# Readiness ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Ready:
    """What "ready" means for a node. `kind` is one of:
    registered  the node is registered with the master (default for ROS nodes)
    topic       `name` is advertised by someone
    service     `name` is available
    message     a first message was received on `name`
    log         a line of the node's log matches the regular expression `name`
    started     the process is running (for programs that are not ROS nodes)
    custom      `check(master) -> bool` returns True; `name` describes it
    """

    kind: str
    name: str = ""
    check: Callable[[Any], bool] | None = None

    def describe(self) -> str:
        return {
            "registered": "registered with the master",
            "topic": f"topic {self.name} advertised",
            "service": f"service {self.name} available",
            "message": f"first message on {self.name}",
            "log": f"log line matching {self.name!r}",
            "started": "process started",
            "custom": self.name or "custom check",
        }[self.kind]


def topic(name: str) -> Ready:
    return Ready("topic", name)


def service(name: str) -> Ready:
    return Ready("service", name)


def message(name: str) -> Ready:
    return Ready("message", name)


def log_line(pattern: str) -> Ready:
    return Ready("log", pattern)


def custom(description: str, check: Callable[[Any], bool]) -> Ready:
    return Ready("custom", description, check)


STARTED = Ready("started")
REGISTERED = Ready("registered")


# Nodes -------------------------------------------------------------------------------------------
@dataclass
class Node:
    """One process of a profile.

    Exactly one of `py` (a script path relative to the repository, run with the venv's python),
    `cpp` (an executable of the catkin package, in catkin_ws/devel/lib/sar/) or `cmd` (any argv)
    names what runs. ROS nodes get `__name:=`, `__ns:=` and the remaps on their command line.
    """

    name: str
    py: str | None = None
    cpp: str | None = None
    cmd: list[str] | None = None
    ns: str = "/"
    args: list[str] = field(default_factory=list)
    params: dict[str, Any] = field(default_factory=dict)  # private parameters (~name)
    params_file: str | None = None  # YAML of private parameters, overlaid by `params`
    schema: str | None = None  # YAML parameter schema (sar_common/params.py)
    remap: dict[str, str] = field(default_factory=dict)
    env: dict[str, str] = field(default_factory=dict)
    machine: str = "base"
    after: list[str] = field(default_factory=list)  # names of nodes that must be ready first
    ready: list[Ready] = field(default_factory=list)  # empty: registered (ROS) / started (cmd)
    ready_timeout_s: float = 30.0
    required: bool = False  # its end ends the launch: exit 0 if it finished with 0, else 1
    respawn: bool = False
    respawn_delay_s: float = 1.0
    respawn_limit: int = 5  # respawns at most this many times; -1 for no limit
    ros: bool | None = None  # a ROS node? default: True for py/cpp, False for cmd
    stop_timeout_s: float = 5.0  # SIGINT → SIGTERM after this; SIGTERM → SIGKILL after half of it
    ros_name: str | None = None  # the ROS node name when it differs from `name` (the profile's key)

    def __post_init__(self) -> None:
        if not NAME_RE.match(self.name):
            raise ProfileError(f"node name {self.name!r}: letters, digits and _ only, starting with a letter")
        given = [x for x in (self.py, self.cpp, self.cmd) if x]
        if len(given) != 1:
            raise ProfileError(f"node {self.name}: give exactly one of py=, cpp=, cmd=")
        if self.ros is None:
            self.ros = self.cmd is None
        if not self.ns.startswith("/"):
            self.ns = "/" + self.ns
        if self.respawn_delay_s < 0 or self.ready_timeout_s <= 0:
            raise ProfileError(f"node {self.name}: respawn_delay_s >= 0 and ready_timeout_s > 0")

    @property
    def fqn(self) -> str:
        """Fully qualified ROS name, e.g. /rover1/mapper."""
        return self.ns.rstrip("/") + "/" + (self.ros_name or self.name)

    @property
    def log_name(self) -> str:
        return self.fqn.strip("/").replace("/", ".")

    def readiness(self) -> list[Ready]:
        return self.ready or [REGISTERED if self.ros else STARTED]

    def resolve(self, name: str) -> str:
        """A topic or service name as this node sees it (relative → in its namespace)."""
        if name.startswith("/"):
            return name
        if name.startswith("~"):
            return self.fqn + "/" + name[1:]
        return self.ns.rstrip("/") + "/" + name

    def resolved_params(self) -> dict[str, Any]:
        """The node's private parameters: file, then `params`; checked against the schema."""
        values: dict[str, Any] = {}
        if self.params_file:
            path = REPO / self.params_file
            try:
                loaded = yaml.safe_load(path.read_text()) or {}
            except (OSError, yaml.YAMLError) as err:
                raise ProfileError(f"node {self.name}: params_file {path}: {err}") from err
            if not isinstance(loaded, dict):
                raise ProfileError(f"node {self.name}: params_file {path} is not a mapping")
            values.update(loaded)
        values.update(self.params)
        if self.schema:
            try:
                schema = ParamSchema.from_yaml(REPO / self.schema)
                values = schema.resolve(values, where=f"node {self.fqn}: ")
            except (ParamError, OSError) as err:
                raise ProfileError(str(err)) from err
        return values


# Profiles ----------------------------------------------------------------------------------------
_ARG_TYPES = {"str": str, "int": int, "float": float, "bool": bool}


@dataclass(frozen=True)
class Arg:
    """A profile argument, given on the command line as name:=value."""

    name: str
    default: Any
    doc: str
    type: str = "str"
    choices: tuple | None = None
    min: float | None = None
    max: float | None = None

    def parse(self, text: str) -> Any:
        try:
            if self.type == "bool":
                low = text.lower()
                if low not in ("true", "false", "1", "0", "yes", "no"):
                    raise ValueError(text)
                value: Any = low in ("true", "1", "yes")
            else:
                value = _ARG_TYPES[self.type](text)
        except ValueError as err:
            raise ProfileError(f"argument {self.name}: {text!r} is not a {self.type}") from err
        if self.choices is not None and value not in self.choices:
            raise ProfileError(f"argument {self.name}: {value!r} is not one of {list(self.choices)}")
        if self.min is not None and value < self.min:
            raise ProfileError(f"argument {self.name}: {value!r} is below the minimum {self.min}")
        if self.max is not None and value > self.max:
            raise ProfileError(f"argument {self.name}: {value!r} is above the maximum {self.max}")
        return value


@dataclass
class Profile:
    name: str
    doc: str
    build: Callable[[SimpleNamespace], list[Node]]
    args: list[Arg] = field(default_factory=list)
    use_sim_time: bool = False
    global_params: dict[str, Any] = field(default_factory=dict)

    def parse_args(self, pairs: list[str]) -> SimpleNamespace:
        known = {a.name: a for a in self.args}
        values = {a.name: a.default for a in self.args}
        for pair in pairs:
            if ":=" not in pair:
                raise ProfileError(f"expected name:=value, got {pair!r}")
            key, text = pair.split(":=", 1)
            if key not in known:
                names = ", ".join(sorted(known)) or "none"
                raise ProfileError(f"profile {self.name}: unknown argument {key!r}; known: {names}")
            values[key] = known[key].parse(text)
        return SimpleNamespace(**values)

    def nodes(self, args: SimpleNamespace) -> list[Node]:
        """The profile's nodes for these arguments, checked as a whole (names, dependencies,
        parameters) so that a bad profile is refused before anything starts."""
        nodes = self.build(args)
        seen: dict[str, Node] = {}
        for n in nodes:
            if n.name in seen:
                raise ProfileError(f"profile {self.name}: two nodes named {n.name}")
            seen[n.name] = n
        for n in nodes:
            for dep in n.after:
                if dep not in seen:
                    raise ProfileError(f"node {n.name}: depends on unknown node {dep!r}")
            n.resolved_params()  # raises on unknown names and bad values
        order_nodes(nodes)  # raises on cycles
        return nodes


def order_nodes(nodes: list[Node]) -> list[Node]:
    """Dependency order (stable: declaration order among independent nodes)."""
    by_name = {n.name: n for n in nodes}
    state: dict[str, int] = {}
    out: list[Node] = []

    def visit(n: Node, path: list[str]) -> None:
        if state.get(n.name) == 2:
            return
        if state.get(n.name) == 1:
            raise ProfileError(f"dependency cycle: {' -> '.join(path + [n.name])}")
        state[n.name] = 1
        for dep in n.after:
            visit(by_name[dep], path + [n.name])
        state[n.name] = 2
        out.append(n)

    for n in nodes:
        visit(n, [])
    return out
