"""The UAV agent (TR §4.1.1): the Base Station's commands (sar_msgs/AgentCommand) become tasks, and
what happens becomes the agent's state and events (sar_msgs/AgentState `detail`). No rospy.

Events: "person_found <color>" (the UAV's own tracker sees a colour it had not, or had lost),
"took_off", "search_complete", "supplies_collected", "supplies_delivered <color>", "landed",
"failed <state>: <reason>".
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from py_nodes.uav_nav.tasks import (
    HOME,
    Executor,
    Handle,
    Nav,
    collect_task,
    deliver_task,
    hover_task,
    land_task,
    search_task,
    take_off_task,
    track_task,
)

# AgentState constants (sar_msgs/AgentState)
TAKE_OFF, SEARCH, TRACK = "take_off", "search", "track"
COLLECT, DELIVER, LAND, IDLE, FAILED = "collect_supplies", "deliver_supplies", "land", "idle", "failed"
COMMANDS = (TAKE_OFF, SEARCH, TRACK, COLLECT, DELIVER, LAND, IDLE)


@dataclass
class Report:
    state: str
    busy: bool
    task_succeeded: bool
    detail: str


def landing_site(target_color: str, target) -> tuple[tuple[float, float] | str | None, bool]:
    """(site, on_rover) of a land command: target_color "rover1" (or "rover") = on the Rover's
    deck; "home" = on the floor where the UAV took off (tasks.HOME); else on the floor at `target`
    (x, y); a NaN or all-zero target (the arena's corner, never a landing site: it is inside the
    walls' inflation) = where the UAV is."""
    if target_color.startswith("rover"):
        return None, True
    if target_color == HOME:
        return HOME, False
    if target is None or not all(math.isfinite(v) for v in target[:2]) or not any(target[:3]):
        return None, False
    return (float(target[0]), float(target[1])), False


class Agent:
    """Commands in, tasks run by an Executor, reports out (`publish(Report)`, on every event and
    whenever the node's timer asks for `report()`)."""

    def __init__(self, nav: Nav, publish, airborne, log=print):
        self.nav, self.publish, self.airborne, self.log = nav, publish, airborne, log
        self.exec = Executor(on_done=self._done)
        self.lock = self.exec.lock   # one lock: a tick's on_done and a command never wait on each other
        self.state = IDLE
        self.busy = False
        self.succeeded = True
        self.detail = ""
        self.color = ""
        self._seen: dict[str, bool] = {}   # colour -> reported and not lost since

    # ---- commands ------------------------------------------------------------------------------
    def command(self, command: str, color: str = "",
                target: tuple[float, float, float] | None = None) -> Handle | None:
        """Starts what the command asks for; an unknown one is reported as failed."""
        with self.lock:
            if command not in COMMANDS:
                self._event(FAILED, False, False, f"failed {command}: unknown command")
                return None
            if command == IDLE:
                self.exec.cancel("idle")
                self._set(IDLE, False, True, "")
                self._hover_if_airborne()
                return None
            self.color = color
            gen = self._task(command, color, target)
            if gen is None:
                self._event(FAILED, False, False, f"failed {command}: target_color needed")
                return None
            self._set(command, True, self.succeeded, "")
            h = self.exec.start(command, gen)
            self._report()
            return h

    def run(self, name: str, gen, color: str = "") -> Handle:
        """Starts a task not given by an AgentCommand (the node's services and actions) under the
        agent's state `name`."""
        with self.lock:
            self.color = color
            self._set(name, True, self.succeeded, "")
            h = self.exec.start(name, gen)
            self._report()
            return h

    def _task(self, command, color, target):
        nav = self.nav
        if command == TAKE_OFF:
            return take_off_task(nav, nav.c.altitude_m)
        if command in (SEARCH, TRACK, COLLECT, DELIVER) and not self.airborne():
            # on the ground (never taken off, or landed by the flight controller's failsafe, e.g.
            # after a mocap stall): take off first, then the task
            inner = self._flight_task(command, color, target)
            return None if inner is None else self._after_take_off(inner)
        return self._flight_task(command, color, target)

    def _after_take_off(self, inner):
        ok, msg = yield from take_off_task(self.nav, self.nav.c.altitude_m)
        if not ok:
            inner.close()
            return False, f"take-off first: {msg}"
        return (yield from inner)

    def _flight_task(self, command, color, target):
        nav = self.nav
        if command == SEARCH:
            return search_task(nav)
        if command == TRACK:
            return track_task(nav, color) if color else None
        if command == COLLECT:
            site = None
            if target is not None and all(math.isfinite(v) for v in target[:2]) and any(target[:2]):
                site = (target[0], target[1])
            return collect_task(nav, site)
        if command == DELIVER:
            return deliver_task(nav, color) if color else None
        if command == LAND:
            return land_task(nav, *landing_site(color, target))
        return None

    def tick(self) -> None:
        self.exec.tick()

    # ---- events ----------------------------------------------------------------------------------
    def _done(self, h: Handle) -> None:
        with self.lock:
            if h.cancelled or h.name == "hover":
                return
            events = {TAKE_OFF: "took_off", SEARCH: "search_complete", COLLECT: "supplies_collected",
                      DELIVER: f"supplies_delivered {self.color}", LAND: "landed"}
            if h.ok:
                self._event(h.name, False, True, events.get(h.name, h.message))
            else:
                self._event(h.name, False, False, f"failed {h.name}: {h.message}")
            self._hover_if_airborne()

    def _hover_if_airborne(self) -> None:
        if self.airborne():
            self.exec.start("hover", hover_task(self.nav))

    def persons_seen(self, seen: dict[str, tuple[bool, bool]]) -> None:
        """The UAV tracker's colours: {colour: (visible, lost)}. A colour is reported when it is
        first seen, and again only after its track was lost (not each time it flickers out of
        view or behind an occluder)."""
        with self.lock:
            for color, (visible, lost) in seen.items():
                if visible and not lost and not self._seen.get(color, False):
                    self._seen[color] = True
                    self._event(self.state, self.busy, self.succeeded, f"person_found {color}")
                elif lost and self._seen.get(color, False):
                    self._seen[color] = False

    def _set(self, state, busy, succeeded, detail) -> None:
        self.state, self.busy, self.succeeded, self.detail = state, busy, succeeded, detail

    def _event(self, state, busy, succeeded, detail) -> None:
        self._set(state, busy, succeeded, detail)
        self.log(f"uav agent: {state}: {detail}")
        self._report()

    def _report(self) -> None:
        self.publish(self.report())

    def report(self) -> Report:
        with self.lock:
            return Report(self.state, self.busy, self.succeeded, self.detail)
