"""Turns what the agents report (sar_msgs/AgentState) into the state machine's events. No rospy.

An agent reports its state at ~2 Hz and on every event; `detail` carries an event as
"<name> [colour]": person_found, arrived, person_lost, exploration_complete, supplies_collected,
supplies_delivered, landed (also took_off). The same detail repeated in the following reports is
one event: a detail is decoded when it differs from the agent's previous one. A task's end is
read from `busy` going from true to false: a finished take-off is the take-off's completion, a
Rover drive that ended without success is a failed drive.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from py_nodes.mission.machine import (
    COLLECT_SUPPLIES,
    DELIVER_SUPPLIES,
    DRIVE_ROVER_TO_DP,
    INIT,
    ROVER,
    SEARCH,
    TAKE_OFF,
    TERMINAL,
    UAV,
    Command,
    MachineConfig,
    MissionMachine,
    Result,
    Sighting,
)

TAKEOFF_DONE_DETAILS = ("took_off", "takeoff_complete", "take_off_complete", "airborne")


@dataclass
class AgentReport:
    name: str
    state: str = ""
    mode: str = ""
    busy: bool = False
    task_succeeded: bool = False
    detail: str = ""
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    stamp_s: float = 0.0


@dataclass
class Outcome:
    """What one report did: the results of the events it caused (accepted and refused)."""

    events: list[tuple[str, str]] = field(default_factory=list)   # (event, colour) decoded
    results: list[Result] = field(default_factory=list)
    commands: list[Command] = field(default_factory=list)


def parse_detail(detail: str) -> tuple[str, str]:
    words = detail.strip().split()
    if not words:
        return "", ""
    return words[0].lower(), (words[1].lower() if len(words) > 1 else "")


class Coordinator:
    """The state machine fed with agent reports; keeps each agent's latest report."""

    def __init__(self, machine: MissionMachine | None = None, config: MachineConfig | None = None):
        self.m = machine or MissionMachine(config)
        self.agents: dict[str, AgentReport] = {}
        self.retries: dict[str, int] = {}  # UAV re-tries per command since the last state change
        self.max_retries = 20
        # a failed UAV task is sent again after 1, 2, 4 ... s (at most 30 s): a task that fails at
        # once (no plan, a refused setpoint) is not re-sent at the report rate
        self.retry_base_s, self.retry_max_s = 1.0, 30.0
        self.pending: tuple[float, Command] | None = None   # (due, command) of the next re-try
        self._state_seen = self.m.state

    def _state_check(self) -> None:
        if self.m.state != self._state_seen:
            self._state_seen, self.retries, self.pending = self.m.state, {}, None

    def on_report(self, r: AgentReport, now_s: float) -> Outcome:
        self._state_check()
        prev = self.agents.get(r.name)
        self.agents[r.name] = r
        out = Outcome()
        if prev is None or r.detail != prev.detail:
            name, color = parse_detail(r.detail)
            if name:
                self._detail_event(r.name, name, color, now_s, out)
        if prev is not None and prev.busy and not r.busy:
            self._task_end(r, now_s, out)
        elif prev is None and not r.busy and r.name == UAV and r.state == TAKE_OFF and r.task_succeeded:
            self._apply("takeoff_completed", "", UAV, now_s, out)
        return out

    def command(self, event: str, now_s: float) -> Result:
        """A terminal command: takeoff, search, abort."""
        res = self.m.handle(f"{event}_command", now_s)
        if res.accepted and event == "takeoff":
            uav = self.agents.get(UAV)  # already airborne (a restart, or a UAV launched flying)
            if uav is not None and uav.state == TAKE_OFF and not uav.busy and uav.task_succeeded:
                self.m.handle("takeoff_completed", now_s, agent=UAV)
        return res

    def tick(self, now_s: float) -> Outcome:
        out = Outcome()
        self._state_check()
        if self.pending is not None and now_s >= self.pending[0]:
            cmd = self.pending[1]
            self.pending = None
            if self.m.commands.get(UAV) == cmd and self.m.state not in TERMINAL:   # still what it should do
                out.commands.append(cmd)
        res = self.m.tick(now_s)
        if res is not None:
            out.events.append(("reacquire_failed", self.m.current_color))
            out.results.append(res)
            out.commands += res.commands
        return out

    # decoding ----------------------------------------------------------------------------------
    def _detail_event(self, agent: str, name: str, color: str, now: float, out: Outcome) -> None:
        m = self.m
        if name in TAKEOFF_DONE_DETAILS and agent == UAV:
            self._apply("takeoff_completed", "", agent, now, out)
        elif name == "person_found":
            m.note_found(color, agent, now)
            if m.reacquiring_since is not None and color == m.current_color:
                self._seen_again(color, now, out)
            elif agent == UAV:
                self._apply("uav_finds_dp", color, agent, now, out)
            elif m.state == DRIVE_ROVER_TO_DP and color == m.current_color:
                self._apply("rover_arrives_dp", color, agent, now, out)  # the Rover sees it: arrived
            else:
                self._apply("rover_finds_dp", color, agent, now, out)
        elif name == "arrived" and agent == ROVER:
            if m.state == DRIVE_ROVER_TO_DP:
                self._apply("rover_arrives_dp", color, agent, now, out)
            elif m.reacquiring_since is not None and color == m.current_color:
                self._seen_again(color, now, out)
            else:
                m.note_found(color, agent, now)
                self._apply("rover_finds_dp", color, agent, now, out)
        elif name == "person_lost":
            self._apply("person_lost", color, agent, now, out)
        elif name == "supplies_collected" and agent == UAV:
            self._apply("supplies_collected", color, agent, now, out)
        elif name == "supplies_delivered" and agent == UAV:
            self._apply("supplies_delivered", color, agent, now, out)
        elif name == "exploration_complete" and agent == ROVER:
            m._log_event("exploration_complete", now, "", agent)
            rover_cmd = m.commands.get(ROVER)
            if m.state == SEARCH and (rover_cmd is None or rover_cmd.command == "map_area"):
                s = m.unrescued_sighting(now)
                cmds = [Command(ROVER, "drive_to_dp", s.color, (s.x, s.y, 0.0)) if s is not None
                        else Command(ROVER, "idle")]
                m._remember(cmds)
                out.commands += cmds
        else:
            m._log_event(name, now, color, agent)
        out.events.append((name, color))

    def on_sighting(self, s: Sighting, now_s: float) -> Outcome:
        """A tracker's estimate: remembered; a person in view of an agent's own camera is also a
        finding (the agents announce a person only when it comes into view, so one already in view
        when the mission returns to search would otherwise go unnoticed)."""
        m = self.m
        m.observe(s)
        out = Outcome()
        if not s.visible or s.lost or s.color in m.rescued or s.agent not in (ROVER, UAV):
            return out
        if m.reacquiring_since is not None and s.color == m.current_color and s.agent == ROVER:
            self._seen_again(s.color, now_s, out)
        elif m.state == SEARCH:
            m.note_found(s.color, s.agent, now_s)
            self._apply("uav_finds_dp" if s.agent == UAV else "rover_finds_dp", s.color, s.agent, now_s, out)
        elif m.state == DRIVE_ROVER_TO_DP and s.agent == ROVER and s.color == m.current_color:
            self._apply("rover_arrives_dp", s.color, s.agent, now_s, out)
        elif s.color != m.current_color:
            m.note_found(s.color, s.agent, now_s)
        return out

    def _task_end(self, r: AgentReport, now: float, out: Outcome) -> None:
        m = self.m
        cmd = m.commands.get(r.name)
        if r.name == UAV and r.state == TAKE_OFF and r.task_succeeded:
            self._apply("takeoff_completed", "", UAV, now, out)
        elif r.name == UAV and cmd is not None and m.state not in (INIT,) + TERMINAL:
            # a UAV task that failed is tried again; a search pattern that ended is flown again
            if cmd.command == "search" and m.state == SEARCH and r.task_succeeded:
                out.commands.append(cmd)
            elif not r.task_succeeded:
                n = self.retries.get(cmd.command, 0)
                if n < self.max_retries:
                    self.retries[cmd.command] = n + 1
                    delay = min(self.retry_base_s * 2 ** n, self.retry_max_s)
                    self.pending = (now + delay, cmd)
        elif r.name == ROVER and cmd is not None and cmd.command == "drive_to_dp" and not r.task_succeeded:
            color = cmd.target_color
            if m.reacquiring_since is not None:
                self._apply("reacquire_failed", color, ROVER, now, out)
            elif m.state == SEARCH:
                m.sighting_visited(color)  # not there: search on, and do not drive there again
                out.commands += m.search_commands(now)
            elif m.state == DRIVE_ROVER_TO_DP:  # drive again towards the latest estimate
                c = m.current_color
                cmds = [Command(ROVER, "drive_to_dp", c, m._where(c))]
                m._remember(cmds)
                out.commands += cmds

    def _seen_again(self, color: str, now: float, out: Outcome) -> None:
        res = self.m.person_seen_again(color, now)
        if res is not None:
            out.results.append(res)
            out.commands += res.commands

    def _apply(self, event: str, color: str, agent: str, now: float, out: Outcome) -> None:
        res = self.m.handle(event, now, color, agent)
        out.results.append(res)
        out.commands += res.commands


SERVING = (DRIVE_ROVER_TO_DP, COLLECT_SUPPLIES, DELIVER_SUPPLIES)
