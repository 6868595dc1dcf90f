"""Life-long ELVIRA: a changing world as versioned events, the three loops (anchoring, optimizer, tasks) on a
discrete-event scheduler, a simulated robot, and the repaired GA compared with a restarted one and with the
rooms hierarchy (see ``docs/lifelong.md``)."""

from elvira_pddl.lifelong.events import (
    AddBox,
    AddConnection,
    AddPlace,
    Event,
    EventError,
    LoggedEvent,
    MoveBox,
    RemoveBox,
    RemoveConnection,
    RemovePlace,
    apply_event,
    apply_events,
    event_from_dict,
    event_to_dict,
    read_event_log,
)
from elvira_pddl.lifelong.optimizers import LifelongOptimizers, adopt_ground, carry_over
from elvira_pddl.lifelong.scenario import SCENARIOS, Scenario, ScenarioConfig, build_scenario, scenario_config
from elvira_pddl.lifelong.scheduler import RealTimeClock, Scheduler, SimulatedClock
from elvira_pddl.lifelong.simulation import RunOptions, Simulation, read_checkpoint

__all__ = [
    "SCENARIOS",
    "AddBox",
    "AddConnection",
    "AddPlace",
    "Event",
    "EventError",
    "LifelongOptimizers",
    "LoggedEvent",
    "MoveBox",
    "RealTimeClock",
    "RemoveBox",
    "RemoveConnection",
    "RemovePlace",
    "RunOptions",
    "Scenario",
    "ScenarioConfig",
    "Scheduler",
    "SimulatedClock",
    "Simulation",
    "adopt_ground",
    "apply_event",
    "apply_events",
    "build_scenario",
    "carry_over",
    "event_from_dict",
    "event_to_dict",
    "read_checkpoint",
    "read_event_log",
    "scenario_config",
]
