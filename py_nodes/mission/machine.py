"""The mission state machine of the Base Station (TR §4.1, Figure 6; TR §8.1.1). No rospy.

States (sar_msgs/MissionState): init, take_off, search, drive_rover_to_dp, collect_supplies,
deliver_supplies, complete, aborted. Each transition of Figure 6 is an event that is accepted only
in the states the figure draws it from; any other event is refused with a reason and changes
nothing:

    event                   from                              to
    takeoff_command         init                              take_off
    takeoff_completed       take_off                          take_off (the UAV is airborne)
    search_command          take_off (after takeoff_completed) search
    uav_finds_dp            search                            drive_rover_to_dp
    rover_finds_dp          search                            collect_supplies
    rover_arrives_dp        drive_rover_to_dp                 collect_supplies
    supplies_collected      collect_supplies                  deliver_supplies
    supplies_delivered      deliver_supplies                  search (persons remain) | complete
    abort_command           any but complete, aborted         aborted

Beyond the report (TR §8.1.1):
- every sighting of a person (by either agent, also one busy with another person) is remembered
  with its last estimate; when the mission returns to search and an unrescued person has been seen,
  the Rover drives to where that person was seen last (the UAV searches meanwhile);
- `person_lost` (the Rover lost the person it tracks in collect/deliver supplies, or the UAV the
  one it tracks in drive_rover_to_dp) starts a re-acquisition: the Rover drives to the last known
  position; if the person is seen again within `reacquire_timeout_s` the state carries on, if not
  (or the drive fails) the mission returns to search (`reacquire_failed`, to search). A finding
  while re-acquiring is the `rover_finds_dp`/`rover_arrives_dp` of that person.

The machine says what each agent must do through `Command`s (AgentCommand fields); the node
publishes them. Time is the caller's (sim time, seconds).
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

INIT, TAKE_OFF, SEARCH = "init", "take_off", "search"
DRIVE_ROVER_TO_DP, COLLECT_SUPPLIES = "drive_rover_to_dp", "collect_supplies"
DELIVER_SUPPLIES = "deliver_supplies"
COMPLETE, ABORTED = "complete", "aborted"
STATES = (INIT, TAKE_OFF, SEARCH, DRIVE_ROVER_TO_DP, COLLECT_SUPPLIES, DELIVER_SUPPLIES, COMPLETE, ABORTED)
TERMINAL = (COMPLETE, ABORTED)

ROVER, UAV = "rover1", "uav1"
LAND_HOME = "home"   # target_color of a land command: where the UAV took off (sar_msgs/AgentCommand)
ESTIMATE_FRESH_S = 0.5  # [s] the UAV's estimate is preferred when at most this much older than the newest
# [s] a tracker's prediction is carried at most this far past its last measurement: a walking
# person keeps a heading for a few seconds, and a turn makes a longer prediction worse than the
# last sighting (0.72 m against 0.49 m over a 4-5 s gap, docs/mission.md)
PREDICT_MAX_S = 2.0

# Figure 6: event -> the states it is allowed from (abort and person_lost beyond the report)
ALLOWED_FROM = {
    "takeoff_command": (INIT,),
    "takeoff_completed": (TAKE_OFF,),
    "search_command": (TAKE_OFF,),
    "uav_finds_dp": (SEARCH,),
    "rover_finds_dp": (SEARCH,),
    "rover_arrives_dp": (DRIVE_ROVER_TO_DP,),
    "supplies_collected": (COLLECT_SUPPLIES,),
    "supplies_delivered": (DELIVER_SUPPLIES,),
    "person_lost": (DRIVE_ROVER_TO_DP, COLLECT_SUPPLIES, DELIVER_SUPPLIES),
    "reacquire_failed": (DRIVE_ROVER_TO_DP, COLLECT_SUPPLIES, DELIVER_SUPPLIES),
    "abort_command": (INIT, TAKE_OFF, SEARCH, DRIVE_ROVER_TO_DP, COLLECT_SUPPLIES, DELIVER_SUPPLIES),
}
EVENTS = tuple(ALLOWED_FROM)


@dataclass
class Command:
    """What one agent is told to do (sar_msgs/AgentCommand)."""

    agent: str
    command: str  # an AgentState constant
    target_color: str = ""
    target: tuple[float, float, float] | None = None


@dataclass
class Sighting:
    """The latest estimate of one person."""

    color: str
    agent: str
    x: float
    y: float
    stamp_s: float  # time of the tracker's last measurement [s]
    visible: bool = True
    lost: bool = False
    visited: bool = False  # the Rover went there and did not find the person (until a newer estimate)
    at_s: float | None = None  # time (x, y) is for, when a prediction past stamp_s [s]


@dataclass
class PersonRecord:
    color: str
    found_by: str = ""
    found_at_s: float | None = None
    rescued_at_s: float | None = None
    rescue_estimate: tuple[float, float] | None = None  # the estimate at rescue, map [m]


@dataclass
class Result:
    accepted: bool
    reason: str
    state: str
    commands: list[Command] = field(default_factory=list)


@dataclass
class MachineConfig:
    persons: int = 2                   # persons to rescue before the mission is complete
    reacquire_timeout_s: float = 60.0  # time the Rover gets to see a lost person again [s]
    sighting_max_age_s: float = 0.0    # sightings older than this are not driven to (0 = any age)


class MissionMachine:
    def __init__(self, config: MachineConfig | None = None):
        self.cfg = config or MachineConfig()
        self.state = INIT
        self.current_color = ""
        self.airborne = False
        self.reacquiring_since: float | None = None
        self.sightings: dict[str, Sighting] = {}
        # each agent's current estimate of each colour, predictions included (not saved: the
        # rescue's estimate falls back on the sightings after a restart)
        self.current: dict[tuple[str, str], Sighting] = {}
        self.seen: dict[tuple[str, str], Sighting] = {}   # each agent's last estimate its camera confirmed
        self.persons: dict[str, PersonRecord] = {}
        self.rescued: list[str] = []
        self.timeline: list[dict] = [{"t_s": 0.0, "state": INIT, "event": "start"}]
        self.events: list[dict] = []
        self.commands: dict[str, Command] = {}  # the latest command of each agent

    # queries -----------------------------------------------------------------------------------
    @property
    def persons_found(self) -> int:
        return sum(1 for p in self.persons.values() if p.found_at_s is not None)

    def allowed(self, event: str) -> bool:
        return self.state in ALLOWED_FROM.get(event, ())

    def unrescued_sighting(self, now_s: float) -> Sighting | None:
        """The most recent sighting of a person not yet rescued (and not being served), if any."""
        best = None
        for s in self.sightings.values():
            if s.color in self.rescued or s.color == self.current_color or s.visited:
                continue
            if self.cfg.sighting_max_age_s > 0 and now_s - s.stamp_s > self.cfg.sighting_max_age_s:
                continue
            if best is None or s.stamp_s > best.stamp_s:
                best = s
        return best

    # inputs ------------------------------------------------------------------------------------
    def observe(self, s: Sighting) -> None:
        """A person estimate from an agent's tracker (any state, any agent): remembered. A lost
        track does not overwrite a better one."""
        if not s.lost:
            self.current[(s.color, s.agent)] = s
            if s.visible:
                self.seen[(s.color, s.agent)] = s
        elif (s.color, s.agent) in self.current:  # the track is gone: neither seen now nor predicted
            self.current[(s.color, s.agent)] = replace(self.current[(s.color, s.agent)], visible=False,
                                                       at_s=None)
        old = self.sightings.get(s.color)
        if s.lost and old is not None and not old.lost:
            return
        if old is None or s.stamp_s > old.stamp_s:  # stamp_s: time of the last measurement
            self.sightings[s.color] = s

    def best_estimate(self, color: str) -> Sighting | None:
        """Where the person is now by the agents' trackers: an estimate some camera confirms at the
        moment — the UAV's when it is as fresh as the newest (its downward camera measured 0.025 m
        mean error against the Rover's 0.08-0.11 m, docs/vision.md). When no camera sees the
        person, the prediction of the tracker that measured it last, carried at most PREDICT_MAX_S
        past that measurement (a 2 s old sighting of a person walking on at 0.24 m/s was 0.48 m off,
        the prediction 0.02 m; over 4-5 s a person who turned round was 0.72 m from it); else the
        last sighting."""
        seen = [x for (c, _), x in self.current.items() if c == color and x.visible]
        if not seen:
            return self._bounded_prediction(color) or self.sightings.get(color)
        newest = max(seen, key=lambda x: x.stamp_s)
        # the UAV's last confirmed estimate, also when its latest image missed the person (a frame
        # or two while it climbs; the Rover's tracker meanwhile re-acquired with an estimate still
        # 0.3 m off from its prediction, seed 6 of a benchmark)
        uav = self.seen.get((color, UAV))
        if uav is not None and newest.stamp_s - uav.stamp_s <= ESTIMATE_FRESH_S:
            return uav
        return newest

    def _bounded_prediction(self, color: str) -> Sighting | None:
        preds = [x for (c, _), x in self.current.items() if c == color and x.at_s is not None]
        if not preds:
            return None
        p = max(preds, key=lambda x: (x.stamp_s, x.agent == UAV))
        last = self.seen.get((color, p.agent))
        gap = p.at_s - p.stamp_s
        if gap <= PREDICT_MAX_S:
            return p
        if last is None or abs(last.stamp_s - p.stamp_s) > 0.05:
            return None  # no confirmed estimate at the tracker's last measurement to shorten towards
        k = PREDICT_MAX_S / gap
        return replace(p, x=last.x + k * (p.x - last.x), y=last.y + k * (p.y - last.y),
                       at_s=p.stamp_s + PREDICT_MAX_S)

    def note_found(self, color: str, agent: str, now_s: float) -> None:
        """A person seen by an agent, whatever the state (counts as found; the first finder)."""
        if color and color not in self.rescued:
            self._found(color, agent, now_s)

    def sighting_visited(self, color: str) -> None:
        """The Rover went to where `color` was seen last and did not find it there."""
        if color in self.sightings:
            self.sightings[color].visited = True

    def search_commands(self, now_s: float) -> list[Command]:
        """The agents' tasks in search (also after the Rover finished or failed one there)."""
        cmds = self._search_commands(now_s)
        self._remember(cmds)
        return cmds

    def handle(self, event: str, now_s: float, color: str = "", agent: str = "") -> Result:
        """Applies one event; refused (nothing changes) when the current state does not allow it."""
        if event not in ALLOWED_FROM:
            return self._refuse(event, f"unknown event {event!r}", now_s, color, agent)
        if not self.allowed(event):
            froms = ", ".join(ALLOWED_FROM[event])
            return self._refuse(event, f"{event} is not allowed in state {self.state} (only from {froms})",
                                now_s, color, agent)
        return getattr(self, f"_on_{event}")(now_s, color, agent)

    def tick(self, now_s: float) -> Result | None:
        """Time-driven transitions: a re-acquisition that takes too long fails."""
        if (self.reacquiring_since is not None and self.cfg.reacquire_timeout_s > 0
                and now_s - self.reacquiring_since > self.cfg.reacquire_timeout_s):
            return self.handle("reacquire_failed", now_s, self.current_color, ROVER)
        return None

    # transitions -------------------------------------------------------------------------------
    def _on_takeoff_command(self, now, color, agent) -> Result:
        return self._go(TAKE_OFF, "takeoff_command", now, [Command(UAV, "take_off"), Command(ROVER, "idle")])

    def _on_takeoff_completed(self, now, color, agent) -> Result:
        if self.airborne:
            return self._refuse("takeoff_completed", "the UAV has already taken off", now, color, agent)
        self.airborne = True
        self._log_event("takeoff_completed", now, color, agent)
        return Result(True, "the UAV is airborne; waiting for the search command", self.state)

    def _on_search_command(self, now, color, agent) -> Result:
        if not self.airborne:
            return self._refuse("search_command", "the UAV has not completed its take-off yet", now, color,
                                agent)
        return self._go(SEARCH, "search_command", now, self._search_commands(now))

    def _on_uav_finds_dp(self, now, color, agent) -> Result:
        if (why := self._not_servable(color)) is not None:
            return self._refuse("uav_finds_dp", why, now, color, agent)
        self._found(color, UAV, now)
        self.current_color = color
        return self._go(DRIVE_ROVER_TO_DP, "uav_finds_dp", now,
                        [Command(UAV, "track", color, self._where(color)),
                         Command(ROVER, "drive_to_dp", color, self._where(color))])

    def _on_rover_finds_dp(self, now, color, agent) -> Result:
        if (why := self._not_servable(color)) is not None:
            return self._refuse("rover_finds_dp", why, now, color, agent)
        self._found(color, ROVER, now)
        self.current_color = color
        return self._go(COLLECT_SUPPLIES, "rover_finds_dp", now, self._collect_commands(color))

    def _on_rover_arrives_dp(self, now, color, agent) -> Result:
        if color != self.current_color:
            return self._refuse("rover_arrives_dp", f"the Rover arrived at {color or '?'}, but the mission "
                                f"serves {self.current_color}", now, color, agent)
        return self._go(COLLECT_SUPPLIES, "rover_arrives_dp", now, self._collect_commands(color))

    def _on_supplies_collected(self, now, color, agent) -> Result:
        c = self.current_color
        return self._go(DELIVER_SUPPLIES, "supplies_collected", now,
                        [Command(UAV, "deliver_supplies", c, self._where(c))])

    def _on_supplies_delivered(self, now, color, agent) -> Result:
        c = self.current_color
        if color and color != c:
            why = f"supplies delivered to {color}, but the mission serves {c}"
            return self._refuse("supplies_delivered", why, now, color, agent)
        rec = self.persons.setdefault(c, PersonRecord(c))
        rec.rescued_at_s = now
        s = self.best_estimate(c)
        rec.rescue_estimate = (s.x, s.y) if s is not None else None
        self.rescued.append(c)
        self.current_color = ""
        if len(self.rescued) >= self.cfg.persons:
            # the UAV returns to where it took off (a landing beside the rescued persons is in their
            # way: one walked into the landed UAV); an abort lands it where it is
            return self._go(COMPLETE, "supplies_delivered", now,
                            [Command(UAV, "land", target_color=LAND_HOME), Command(ROVER, "idle")], rescued=c)
        return self._go(SEARCH, "supplies_delivered", now, self._search_commands(now), rescued=c)

    def _on_person_lost(self, now, color, agent) -> Result:
        if color and color != self.current_color:
            return self._refuse("person_lost", f"{color} lost, but the mission serves {self.current_color}",
                                now, color, agent)
        tracker = UAV if self.state == DRIVE_ROVER_TO_DP else ROVER
        if agent and agent != tracker:
            return self._refuse("person_lost", f"{agent} lost {color}, but {tracker} tracks it", now, color,
                                agent)
        if self.reacquiring_since is not None:
            return self._refuse("person_lost", "already searching the last known area", now, color, agent)
        self.reacquiring_since = now
        self._log_event("person_lost", now, color, agent)
        c = self.current_color
        cmds = [Command(ROVER, "drive_to_dp", c, self._where(c))]
        if self.state == DRIVE_ROVER_TO_DP:  # the UAV searches the last known area from above
            cmds.append(Command(UAV, "track", c, self._where(c)))
        self._remember(cmds)
        return Result(True, f"{c} lost: the Rover searches the last known area", self.state, cmds)

    def _on_reacquire_failed(self, now, color, agent) -> Result:
        if self.reacquiring_since is None:
            return self._refuse("reacquire_failed", "no re-acquisition is running", now, color, agent)
        self.current_color = ""
        return self._go(SEARCH, "reacquire_failed", now, self._search_commands(now))

    def _on_abort_command(self, now, color, agent) -> Result:
        return self._go(ABORTED, "abort_command", now, [Command(UAV, "land"), Command(ROVER, "idle")])

    # the re-acquisition succeeds through a finding of the person served
    def person_seen_again(self, color: str, now_s: float) -> Result | None:
        """The agent that lost the person sees it again: the current state carries on."""
        if self.reacquiring_since is None or color != self.current_color:
            return None
        self.reacquiring_since = None
        self._log_event("person_reacquired", now_s, color, ROVER)
        cmds = []
        if self.state in (COLLECT_SUPPLIES, DELIVER_SUPPLIES):
            cmds.append(Command(ROVER, "track", color))
        elif self.state == DRIVE_ROVER_TO_DP:
            cmds.append(Command(UAV, "track", color, self._where(color)))
        self._remember(cmds)
        return Result(True, f"{color} seen again", self.state, cmds)

    # helpers -----------------------------------------------------------------------------------
    def _not_servable(self, color: str) -> str | None:
        if not color:
            return "a finding needs the person's colour"
        if color in self.rescued:
            return f"{color} has already been rescued"
        return None

    def _found(self, color: str, agent: str, now: float) -> None:
        rec = self.persons.setdefault(color, PersonRecord(color))
        if rec.found_at_s is None:
            rec.found_at_s, rec.found_by = now, agent

    def _where(self, color: str) -> tuple[float, float, float] | None:
        s = self.sightings.get(color)
        return (s.x, s.y, 0.0) if s is not None else None

    def _collect_commands(self, color: str) -> list[Command]:
        return [Command(ROVER, "track", color), Command(UAV, "collect_supplies", color)]

    def _search_commands(self, now: float) -> list[Command]:
        s = self.unrescued_sighting(now)
        rover = (Command(ROVER, "drive_to_dp", s.color, (s.x, s.y, 0.0)) if s is not None
                 else Command(ROVER, "map_area"))
        return [rover, Command(UAV, "search")]

    def _go(self, to: str, event: str, now: float, cmds: list[Command], rescued: str = "") -> Result:
        frm = self.state
        self.state = to
        self.reacquiring_since = None
        entry = {"t_s": round(now, 3), "state": to, "event": event, "from": frm}
        if self.current_color:
            entry["color"] = self.current_color
        if rescued:
            entry["rescued"] = rescued
        self.timeline.append(entry)
        self._remember(cmds)
        return Result(True, f"{event}: {frm} -> {to}", to, cmds)

    def _remember(self, cmds: list[Command]) -> None:
        for c in cmds:
            self.commands[c.agent] = c

    def _refuse(self, event, reason, now, color, agent) -> Result:
        return Result(False, reason, self.state)

    def _log_event(self, event, now, color, agent) -> None:
        self.events.append({"t_s": round(now, 3), "event": event, "color": color, "agent": agent})

    # persistence -------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {
            "state": self.state, "current_color": self.current_color, "airborne": self.airborne,
            "reacquiring_since": self.reacquiring_since,
            "sightings": {k: asdict(v) for k, v in self.sightings.items()},
            "persons": {k: asdict(v) for k, v in self.persons.items()},
            "rescued": list(self.rescued), "timeline": self.timeline, "events": self.events,
            "commands": {k: asdict(v) for k, v in self.commands.items()},
        }

    @classmethod
    def from_dict(cls, d: dict, config: MachineConfig | None = None) -> MissionMachine:
        m = cls(config)
        if d.get("state") not in STATES:
            raise ValueError(f"saved mission state {d.get('state')!r} is not one of {list(STATES)}")
        m.state, m.current_color = d["state"], d.get("current_color", "")
        m.airborne = d.get("airborne", False)
        m.reacquiring_since = d.get("reacquiring_since")
        m.sightings = {k: Sighting(**v) for k, v in d.get("sightings", {}).items()}
        for k, v in d.get("persons", {}).items():
            if v.get("rescue_estimate") is not None:
                v["rescue_estimate"] = tuple(v["rescue_estimate"])
            m.persons[k] = PersonRecord(**v)
        m.rescued = list(d.get("rescued", []))
        m.timeline = list(d.get("timeline", m.timeline))
        m.events = list(d.get("events", []))
        for k, v in d.get("commands", {}).items():
            if v.get("target") is not None:
                v["target"] = tuple(v["target"])
            m.commands[k] = Command(**v)
        return m

    def save(self, path: str | Path) -> None:
        """Writes the state atomically (a restarted machine must never read half a file)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(json.dumps(self.to_dict(), indent=1))
        tmp.replace(path)

    @classmethod
    def load(cls, path: str | Path, config: MachineConfig | None = None) -> MissionMachine:
        return cls.from_dict(json.loads(Path(path).read_text()), config)


def distance(a: tuple[float, float], b: tuple[float, float]) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])
