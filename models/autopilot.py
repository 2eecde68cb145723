"""PID course autopilot for a first-order Nomoto ship, designed with python-control.

Design (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2011, §12.4,
PID pole placement for the Nomoto model ``T r' + r = K delta``, written as the mass-damper
``m r' + d r = delta`` with ``m = T/K``, ``d = 1/K``)::

    Kp = m wn^2
    Kd = 2 zeta wn m - d
    Ki = Kp wn / 10

The controller acts on the wrapped course error ``e = wrap(psi_d - psi)`` (proportional and
integral) and on the measured yaw rate ``r`` (derivative on measurement, first-order filter with
time constant ``Tf``). Anti-windup is by back-calculation (Astrom & Hagglund, *Advanced PID
control*, 2006, §3.5): the integrator is driven back by ``(delta - delta_c)/Tt`` whenever the
rudder ``delta`` (after servo angle and rate limits) differs from the command ``delta_c``.

Continuous state space, states ``x = [integral term (rad), filtered yaw rate (rad/s)]``,
inputs ``u = [e, r, delta - delta_c]``, output ``delta_c``::

    x1' = Ki e + (delta - delta_c) / Tt
    x2' = (r - x2) / Tf
    delta_c = Kp e + x1 - Kd x2

It is discretised with ``control.c2d`` (zero-order hold) at the ship model's internal step; the
ship model steps the discrete matrices python-control returns.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np


@dataclass(frozen=True)
class AutopilotDesign:
    """Gains and the continuous/discrete state-space realisations of the course autopilot."""

    kp: float
    ki: float
    kd: float
    derivative_filter_time: float
    tracking_time: float
    step: float
    continuous: control.StateSpace
    discrete: control.StateSpace

    @property
    def discrete_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C, D)`` of the discrete controller, as float arrays."""
        d = self.discrete
        return (np.asarray(d.A, float), np.asarray(d.B, float),
                np.asarray(d.C, float), np.asarray(d.D, float))


def pid_gains(nomoto_gain: float, nomoto_time_constant: float,
              natural_frequency: float, damping: float) -> tuple[float, float, float]:
    """Fossen's pole-placement PID gains ``(Kp, Ki, Kd)`` for the Nomoto model.

    >>> kp, ki, kd = pid_gains(0.185, 107.3, 0.05, 0.9)
    >>> round(kp, 4), round(ki, 6), round(kd, 3)
    (1.45, 0.00725, 46.795)
    """
    if nomoto_gain <= 0 or nomoto_time_constant <= 0:
        raise ValueError("Nomoto gain and time constant must be positive")
    if natural_frequency <= 0 or damping <= 0:
        raise ValueError("autopilot natural frequency and damping must be positive")
    m = nomoto_time_constant / nomoto_gain
    d = 1.0 / nomoto_gain
    kp = m * natural_frequency ** 2
    kd = 2.0 * damping * natural_frequency * m - d
    ki = kp * natural_frequency / 10.0
    if kd < 0.0:
        raise ValueError(
            f"autopilot natural frequency {natural_frequency:g} rad/s is too low for this ship: "
            f"Kd = 2 zeta wn T/K - 1/K < 0 (needs wn > 1/(2 zeta T) = "
            f"{1.0 / (2.0 * damping * nomoto_time_constant):.3g} rad/s)")
    return kp, ki, kd


def controller_state_space(kp: float, ki: float, kd: float, derivative_filter_time: float,
                           tracking_time: float) -> control.StateSpace:
    """Continuous PID with filtered derivative on measured yaw rate and back-calculation."""
    tf = derivative_filter_time
    a = [[0.0, 0.0], [0.0, -1.0 / tf]]
    b = [[ki, 0.0, 1.0 / tracking_time], [0.0, 1.0 / tf, 0.0]]
    c = [[1.0, -kd]]
    d = [[kp, 0.0, 0.0]]
    return control.ss(a, b, c, d, inputs=["course_error", "yaw_rate", "saturation_error"],
                      outputs=["rudder_command"], states=["integral", "filtered_yaw_rate"],
                      name="course_autopilot")


def design_course_autopilot(nomoto_gain: float, nomoto_time_constant: float,
                            natural_frequency: float = 0.06, damping: float = 0.8,
                            step: float = 0.1,
                            derivative_filter_time: float = 2.0) -> AutopilotDesign:
    """Design the PID course autopilot and discretise it at ``step`` seconds.

    The tracking time of the anti-windup is ``Tt = sqrt(Ti Td)`` with ``Ti = Kp/Ki`` and
    ``Td = Kd/Kp`` (Astrom & Hagglund's rule of thumb), bounded below by ``step``.
    """
    if step <= 0:
        raise ValueError("autopilot step must be positive")
    kp, ki, kd = pid_gains(nomoto_gain, nomoto_time_constant, natural_frequency, damping)
    ti = kp / ki
    td = kd / kp
    tracking_time = max(math.sqrt(ti * max(td, step)), step)
    continuous = controller_state_space(kp, ki, kd, derivative_filter_time, tracking_time)
    discrete = control.c2d(continuous, step, method="zoh")
    return AutopilotDesign(kp, ki, kd, derivative_filter_time, tracking_time, step,
                           continuous, discrete)


def nomoto_heading_plant(nomoto_gain: float, nomoto_time_constant: float) -> control.StateSpace:
    """Linear Nomoto plant from rudder to ``[heading, yaw rate]`` (``psi' = r``, ``T r' + r = K delta``)."""
    k, t = nomoto_gain, nomoto_time_constant
    return control.ss([[0.0, 1.0], [0.0, -1.0 / t]], [[0.0], [k / t]], np.eye(2), np.zeros((2, 1)),
                      inputs=["rudder"], outputs=["heading", "yaw_rate"],
                      states=["heading", "yaw_rate"], name="nomoto")


def linear_closed_loop(design: AutopilotDesign, nomoto_gain: float,
                       nomoto_time_constant: float) -> control.StateSpace:
    """Closed loop from course order to heading, without rudder limits (the linear design model).

    Used to check the design with ``control.poles`` and ``control.step_info``.
    """
    plant = nomoto_heading_plant(nomoto_gain, nomoto_time_constant)
    ctrl = design.continuous
    # No saturation in the linear loop, so the anti-windup input is zero.
    summing = control.summing_junction(inputs=["course_order", "-heading"], output="course_error",
                                       name="course_error_sum")
    zero_sat = control.ss([], [], [], [[0.0]], inputs=["zero"], outputs=["saturation_error"],
                          name="no_saturation")
    return control.interconnect(
        [plant, ctrl, summing, zero_sat],
        connections=[
            ["nomoto.rudder", "course_autopilot.rudder_command"],
            ["course_autopilot.course_error", "course_error_sum.course_error"],
            ["course_error_sum.heading", "nomoto.heading"],
            ["course_autopilot.yaw_rate", "nomoto.yaw_rate"],
            ["course_autopilot.saturation_error", "no_saturation.saturation_error"],
        ],
        inplist=["course_error_sum.course_order", "no_saturation.zero"],
        inputs=["course_order", "zero"],
        outlist=["nomoto.heading", "nomoto.yaw_rate", "course_autopilot.rudder_command"],
        outputs=["heading", "yaw_rate", "rudder_command"],
        name="course_loop")
