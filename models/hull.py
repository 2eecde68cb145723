"""The Mariner-class hull's published values that more than the ship model need (SI units).

Fossen's Mariner-class cargo ship (Chislett & Strøm-Tejsen 1965; Fossen, *Handbook of Marine
Craft Hydrodynamics and Motion Control*, 2011, and ``mariner.m`` of the MSS toolbox), and the
IMO manoeuvring standard's stopping criterion (IMO MSC.137(76), 2002, §5.3.3: a track reach of
at most 15 ship lengths in the full-astern stopping test). :mod:`navgame.models.ship` builds the
ship model from them; the game controller needs the deceleration only, without the ship model
and its control-design dependencies.
"""

MARINER_GAIN = 0.185            # K, 1/s
MARINER_TIME_CONSTANT = 107.3   # T, s
MARINER_SPEED = 7.72            # U, m/s
MARINER_LENGTH = 160.93         # L, m
#: Non-dimensional surge time constant ``(m' − X'_u̇)/(−X'_u)`` from the Mariner's surge
#: derivatives ``m' = 798e-5``, ``X'_u̇ = −42e-5``, ``X'_u = −184e-5``.
MARINER_SURGE_TIME_CONSTANT_NONDIM = (798e-5 + 42e-5) / 184e-5
#: Mean deceleration (m/s²) of the IMO stopping criterion for the Mariner at 15 kn (7.7175 m/s):
#: ``u₀² / (2 · 15 L)``; a ship that meets the standard stops at least this fast.
IMO_STOPPING_DECELERATION = 7.7175 ** 2 / (2.0 * 15.0 * MARINER_LENGTH)
