"""``Fleet``: not MORSE, a morsim extension (doc/fleet-streams.md).

    from morsim.builder import *

    for i in range(1000):
        robot = ATRV("r%d" % i)
        robot.translate(x=3.0 * i)
        robot.append(Pose("pose"))
        robot.append(MotionVW("motion"))
    Fleet("swarm", "r*", sensor="pose", actuator="motion")
    env = Environment("empty", fastmode=True)

A fleet gives a group of robots one aggregate sensor stream (``swarm.pose``:
one line per tick, every member's record keyed by robot name) and one
aggregate command stream (``swarm.motion``: lines keyed by robot name),
ports from ``simulation get_stream_port``. Members need no stream of their
own (``add_stream``), so a scene can have more robots than there are ports.
MORSE has no such thing: a script that uses it runs on morsim only.
"""

from . import _core


class Fleet:
    """``Fleet(name, robots="*", sensor=None, actuator=None, sensor_port=None,
    actuator_port=None)``.

    ``robots``: a glob pattern over robot names (``"r*"``; every robot by
    default), or a list of robots (the builder's objects or their names).
    ``sensor`` / ``actuator``: the short name of the component of each
    member the fleet streams (``"pose"`` for ``<robot>.pose``); at least one.
    The ports are hints, as ``add_stream('socket', port=N)``'s; otherwise the
    next free ports after the components' streams."""

    def __init__(self, name, robots="*", sensor=None, actuator=None, sensor_port=None,
                 actuator_port=None):
        if not isinstance(name, str) or not name or "." in name:
            raise ValueError("Fleet: a name without dots, e.g. 'swarm'")
        if sensor is None and actuator is None:
            raise ValueError("Fleet %s: give a sensor, an actuator or both" % name)
        for what, v in (("sensor", sensor), ("actuator", actuator)):
            if v is not None and (not isinstance(v, str) or not v or "." in v):
                raise ValueError("Fleet %s: %s is a component's short name ('pose')" % (name, what))
        for what, v in (("sensor_port", sensor_port), ("actuator_port", actuator_port)):
            if v is not None and (not isinstance(v, int) or not 0 <= v <= 65535):
                raise ValueError("Fleet %s: %s is a port from 0 to 65535" % (name, what))
        if not isinstance(robots, str):
            robots = list(robots)
        self.name = name
        self.robots = robots
        self.sensor = sensor
        self.actuator = actuator
        self.sensor_port = sensor_port
        self.actuator_port = actuator_port
        _core._state.fleets.append(self)

    def _entry(self):
        """The scene document's entry (doc/scene-format.md, "fleets")."""
        if isinstance(self.robots, str):
            robots = self.robots
        else:
            robots = [r if isinstance(r, str) else r.name for r in self.robots]
        entry = {"name": self.name, "robots": robots}
        for key in ("sensor", "actuator", "sensor_port", "actuator_port"):
            value = getattr(self, key)
            if value is not None:
                entry[key] = value
        return entry
