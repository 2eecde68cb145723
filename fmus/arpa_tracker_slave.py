"""``ArpaTracker`` FMU: radar, gyro and log errors, one Kalman filter per target, DCPA/TCPA.

The numerics are :class:`navgame.models.tracking.ArpaTracker`; this slave only maps FMI variables
onto it. ``capacity`` target slots (class attribute; the builder's generated entry class
overrides it with ``--max-targets``) give the structured variables

* inputs ``own.north``, ``own.east``, ``own.course``, ``own.speed`` (the own ship's true state:
  GPS position, and the course/speed the gyro and log measure) and per slot ``target[k].north``,
  ``target[k].east`` (true target position) and ``target[k].present`` (Boolean: slot in use);
* outputs ``own.measured_course``, ``own.measured_speed`` (the damped gyro/log readings the
  relative motion is computed from) and per slot ``track[k].status`` (Integer: 0 none,
  1 acquiring, 2 tracked, 3 coasting, 4 lost), ``track[k].range``, ``track[k].bearing``,
  ``track[k].course``, ``track[k].speed``, ``track[k].dcpa``, ``track[k].tcpa``,
  ``track[k].north``, ``track[k].east`` (zeros unless the status is 1-3);
* parameters: every field of :class:`~navgame.models.sensors.SensorParameters` and
  :class:`~navgame.models.tracking.TrackerParameters` under its own name, and ``seed``.

``doStep(t, h)`` observes the inputs at ``t`` (a radar scan when one is due: every
``scan_period``, not every step) and sets the outputs to the tracker's picture at ``t + h``.
Outputs are zero (status 0) until the first ``doStep``.

Cost per step: the Kalman filters run only on scan steps, and the target inputs are read only
then. Every step extrapolates the tracks to ``t + h`` (positions, range, bearing, DCPA, TCPA
change with the own ship's motion; :meth:`ArpaTracker.picture`, vectorised over all slots) and
writes the outputs as two slice assignments into the flat value store (the value references of
each track slot are contiguous: status, then ``TRACK_REAL_OUTPUTS``; checked at construction).
"""
from __future__ import annotations

from dataclasses import fields

import numpy as np
from pythonfmu.variables import Boolean, Integer

from navgame.fmus.base import NavgameSlave
from navgame.models.sensors import SensorParameters
from navgame.models.tracking import PICTURE_FIELDS, ArpaTracker, ShipFix, TrackerParameters

# Process-noise spectral density; registered here because the base table has no m^2/s^3.

#: FMI unit and description of every model parameter (defaults come from the dataclasses).
PARAMETER_DOC = {
    "range_sigma": ("m", "standard deviation of the radar range error"),
    "bearing_sigma": ("rad", "standard deviation of the radar bearing error"),
    "gyro_sigma": ("rad", "standard deviation of the gyro course error"),
    "log_sigma": ("m/s", "standard deviation of the log speed error"),
    "range_bias": ("m", "radar range bias"),
    "bearing_bias": ("rad", "radar bearing bias"),
    "gyro_bias": ("rad", "gyro course bias (delta psi_0)"),
    "log_bias": ("m/s", "log speed bias (delta V_0)"),
    "scan_period": ("s", "radar scan period"),
    "max_range": ("m", "radar tracking range"),
    "detection_probability": ("1", "probability of detecting a target in range on a scan"),
    "process_noise": ("m2/s3", "white-noise acceleration spectral density q of the filters"),
    "manoeuvre_process_noise": ("m2/s3", "q while a target manoeuvre is detected"),
    "manoeuvre_threshold": ("1", "threshold on the fading NIS sum of the manoeuvre detector"),
    "initial_velocity_sigma": ("m/s", "velocity standard deviation of a new track"),
    "hits_to_confirm": (None, "detections after which a track is tracked"),
    "miss_window": (None, "scans over which misses are counted"),
    "misses_to_lose": (None, "misses within miss_window after which a track is lost"),
    "own_course_time_constant": ("s", "damping time constant of the gyro reading (0 = raw)"),
    "own_speed_time_constant": ("s", "damping time constant of the log reading (0 = raw)"),
    "target_course_bias": ("rad", "bias added to reported target courses (delta psi_k)"),
    "target_speed_bias": ("m/s", "bias added to reported target speeds (delta V_k)"),
}
OWN_INPUTS = (
    ("north", "m", "own ship north position (GPS)"),
    ("east", "m", "own ship east position (GPS)"),
    ("course", "rad", "own ship true course, measured by the gyro"),
    ("speed", "m/s", "own ship true speed, measured by the log"),
)
#: Real outputs of each track slot, in the order they are published.
TRACK_REAL_OUTPUTS = (
    ("range", "m", None, "range from the own ship"),
    ("bearing", "rad", None, "true bearing from the own ship"),
    ("course", "rad", None, "true course of the target (reported, bias included)"),
    ("speed", "m/s", None, "true speed of the target (reported, bias included)"),
    ("dcpa", "m", None, "distance at the closest point of approach"),
    ("tcpa", "s", "min", "time to the closest point of approach (0 when receding)"),
    ("north", "m", None, "estimated north position"),
    ("east", "m", None, "estimated east position"),
)


class ArpaTrackerSlave(NavgameSlave):
    """FMI 2.0 co-simulation slave of the own ship's ARPA (radar tracker)."""

    author = "navgame"
    description = "ARPA: radar, gyro and log errors, Kalman target tracks, DCPA/TCPA"
    capacity = 20
    state_attributes = ("tracker",)
    #: no track before the first scan: the outputs keep their start values through initialisation
    outputs_calculated_at_initialization = False

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.tracker: ArpaTracker | None = None
        self._declare_parameters()
        self.vr_own = [self.declare(f"own.{name}", "input", 0.0, unit=unit, description=text)
                       for name, unit, text in OWN_INPUTS]
        slots = range(1, self.capacity + 1)
        self.vr_target_north = [self.declare(f"target[{k}].north", "input", 0.0, unit="m",
                                             description=f"true north position of target {k}")
                                for k in slots]
        self.vr_target_east = [self.declare(f"target[{k}].east", "input", 0.0, unit="m",
                                            description=f"true east position of target {k}")
                               for k in slots]
        self.vr_target_present = [self.declare(f"target[{k}].present", "input", False,
                                               kind=Boolean, description=f"slot {k} holds a target")
                                  for k in slots]
        self.vr_own_measured = [
            self.declare("own.measured_course", "output", 0.0, unit="rad",
                         description="own course from the gyro, as used by the tracker"),
            self.declare("own.measured_speed", "output", 0.0, unit="m/s",
                         description="own speed from the log, as used by the tracker")]
        self.vr_status = []
        self.vr_track_real = []   # slot-major: slot 1's TRACK_REAL_OUTPUTS, then slot 2's, ...
        for k in slots:
            self.vr_status.append(self.declare(
                f"track[{k}].status", "output", 0, kind=Integer,
                description="0 none, 1 acquiring, 2 tracked, 3 coasting, 4 lost"))
            for name, unit, display, text in TRACK_REAL_OUTPUTS:
                self.vr_track_real.append(self.declare(
                    f"track[{k}].{name}", "output", 0.0, unit=unit, description=text,
                    display_unit=display if display else "default"))
        self._layout()

    def _layout(self) -> None:
        """Slices of the value store that step/publish read and write in one go.

        Each group of variables was declared with consecutive value references; this checks it,
        so that a change of the declaration order cannot silently scramble the outputs.
        """
        n, width = self.capacity, 1 + len(TRACK_REAL_OUTPUTS)

        def block(vrs, stride=1):
            start = vrs[0]
            if list(vrs) != list(range(start, start + stride * len(vrs), stride)):
                raise RuntimeError("ArpaTracker variables are not laid out contiguously")
            return slice(start, start + stride * (len(vrs) - 1) + 1, stride)

        self._own_inputs = block(self.vr_own)
        self._target_north = block(self.vr_target_north)
        self._target_east = block(self.vr_target_east)
        self._target_present = block(self.vr_target_present)
        self._own_measured = block(self.vr_own_measured)
        self._track_status = block(self.vr_status, width)
        self._track_outputs = slice(self.vr_status[0], self.vr_status[0] + n * width)
        if self.vr_track_real != [vr for k in range(n) for vr in
                                  range(self.vr_status[k] + 1, self.vr_status[k] + width)]:
            raise RuntimeError("ArpaTracker track outputs are not laid out slot by slot")
        # rows of the tracker's picture in output order, and the (slot, output) table
        self._picture_rows = np.array([PICTURE_FIELDS.index(name)
                                       for name, *_ in TRACK_REAL_OUTPUTS])
        self._table = np.zeros((n, width))

    def _declare_parameters(self) -> None:
        defaults = {**vars(SensorParameters()), **vars(TrackerParameters())}
        for name, (unit, text) in PARAMETER_DOC.items():
            if unit is None:
                self.declare(name, "parameter", int(defaults[name]), kind=Integer, description=text)
            else:
                self.declare(name, "parameter", float(defaults[name]), unit=unit, description=text)
        self.declare("seed", "parameter", 0, kind=Integer,
                     description="seed of the random generator behind every sensor error")

    # -- model -----------------------------------------------------------------------------
    def model_parameters(self) -> tuple[SensorParameters, TrackerParameters]:
        """The sensor and tracker parameters from the FMU parameters (validated)."""
        def collect(cls):
            return cls(**{f.name: self.value(f.name) for f in fields(cls)})
        return collect(SensorParameters), collect(TrackerParameters)

    def initialize_model(self) -> None:
        sensors, tracking = self.model_parameters()
        self.tracker = ArpaTracker(self.capacity, sensors, tracking, seed=int(self.value("seed")))

    def step(self, current_time: float, step_size: float) -> None:
        values, tracker = self._values, self.tracker
        own = ShipFix(*map(float, values[self._own_inputs]))
        if tracker.scan_due(current_time):
            tracker.observe(current_time, own, np.array(values[self._target_north], float),
                            np.array(values[self._target_east], float),
                            np.array(values[self._target_present], bool))
        else:
            tracker.observe(current_time, own, None, None, None)
        self.publish(current_time + step_size)

    def publish(self, time: float) -> None:
        """Write the tracker's picture at ``time`` to the outputs."""
        tracker, table, values = self.tracker, self._table, self._values
        # table[k] = (status, TRACK_REAL_OUTPUTS...) of slot k+1, i.e. the output block in order
        np.take(tracker.picture(time), self._picture_rows, axis=0, out=table[:, 1:].T, mode="clip")
        values[self._track_outputs] = table.ravel().tolist()
        values[self._track_status] = tracker.status.tolist()
        values[self._own_measured] = tracker.own_measured_course, tracker.own_measured_speed
