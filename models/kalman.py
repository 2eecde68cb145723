"""Kalman filter of an ARPA track: the nearly-constant-velocity model and its two backends.

Model (one filter per target slot of :class:`navgame.models.tracking.ArpaTracker`)
    Nearly-constant-velocity model in the local frame, state ``x = [n, e, v_n, v_e]`` (m, m/s)
    over ground. Between scans ``dt`` apart (Bar-Shalom, Li & Kirubarajan 2001, *Estimation with
    Applications to Tracking and Navigation*, §6.2.2, continuous white-noise acceleration of
    power spectral density ``q``)::

        F = [[I, dt I], [0, I]]
        Q = q [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]]

    Measurement: the radar's polar ``(r, b)`` converted to the target's position, the own ship's
    position being GPS (= true position here)::

        z = [n_0 + r cos b, e_0 + r sin b],   H = [I, 0]
        R = J diag(sigma_r^2, sigma_b^2) J^T,   J = [[cos b, -r sin b], [sin b, r cos b]]

    the first-order converted-measurement covariance (ibid. §1.4.2, "Conversion of
    measurements"). A missed scan is ``update(None)``: the prior becomes the posterior.

Implementations
    :class:`BatchedKalmanFilter` holds every slot's ``x`` (shape ``(N, 4)``) and ``P``
    (``(N, 4, 4)``) in stacked numpy arrays and runs filterpy's equations (predict
    ``P = F P F^T + Q``, update in Joseph form, ``update(None)`` for a miss) on all slots in one
    call, boolean masks selecting the slots that have a track or a detection. filterpy's
    ``KalmanFilter``, one per slot, stays available as the reference
    (``ArpaTracker(..., filter_backend="filterpy")``, :class:`FilterpyKalmanFilters`);
    ``tests/crosscheck/test_batched_kf_vs_filterpy.py`` shows that both give the same tracks to
    1e-9 (the Table 1 co-simulation records the same time series to the bit). Why batched:
    filterpy's cost per track is almost all per-call Python overhead on 4x4 matrices, which the
    batched filter pays once per scan for all slots (the timings are in docs/measurements.md).
"""
from __future__ import annotations

import numpy as np
from filterpy.kalman import KalmanFilter

#: Measurement dimension n_z (north, east).
MEASUREMENT_DIM = 2
#: Floor on the converted measurement variance (m^2), keeps S invertible for noise-free radars.
MIN_MEASUREMENT_VARIANCE = 1e-6
#: Measurement matrix ``H = [I, 0]``: the radar measures the position of the state.
CV_MEASUREMENT = np.hstack([np.eye(2), np.zeros((2, 2))])
_IDENTITY_4 = np.eye(4)
#: Signs of the adjugate of a 2x2 matrix.
_ADJUGATE_SIGNS = np.array([[1.0, -1.0], [-1.0, 1.0]])


def cv_transition(dt) -> np.ndarray:
    """State transition ``F = [[I, dt I], [0, I]]`` of the constant-velocity model.

    A scalar ``dt`` gives one ``(4, 4)`` matrix, an array of them a stack ``dt.shape + (4, 4)``.

    >>> cv_transition(2.0) @ np.array([0.0, 0.0, 1.0, -1.0])
    array([ 2., -2.,  1., -1.])
    >>> cv_transition(np.array([1.0, 3.0]))[:, 1, 3]
    array([1., 3.])
    """
    dt = np.asarray(dt, float)
    F = np.empty(dt.shape + (4, 4))
    F[...] = _IDENTITY_4
    F[..., 0, 2] = F[..., 1, 3] = dt
    return F


def cv_process_noise(dt, q) -> np.ndarray:
    """Discretised continuous white-noise acceleration ``Q`` for state ``[n, e, v_n, v_e]``.

    ``Q = q [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]]`` (Bar-Shalom et al. 2001, eq. 6.2.2-12;
    filterpy's ``Q_continuous_white_noise(2, dt, q, block_size=2, order_by_dim=False)``).
    ``dt`` and ``q`` broadcast; arrays give a stack ``shape + (4, 4)``.

    >>> cv_process_noise(3.0, 1.0)[[0, 0, 2], [0, 2, 2]]
    array([9. , 4.5, 3. ])
    >>> cv_process_noise(np.array([1.0, 2.0]), 3.0)[:, 2, 2]
    array([3., 6.])
    """
    dt, q = np.asarray(dt, float), np.asarray(q, float)
    Q = np.zeros(np.broadcast_shapes(dt.shape, q.shape) + (4, 4))
    Q[..., 0, 0] = Q[..., 1, 1] = dt ** 3 / 3.0 * q
    Q[..., 0, 2] = Q[..., 2, 0] = Q[..., 1, 3] = Q[..., 3, 1] = dt ** 2 / 2.0 * q
    Q[..., 2, 2] = Q[..., 3, 3] = dt * q
    return Q


def converted_measurement_covariance(range_, bearing, range_sigma, bearing_sigma) -> np.ndarray:
    """Covariance of a polar measurement converted to north/east, shape ``(..., 2, 2)``.

    First-order conversion ``R = J diag(sigma_r^2, sigma_b^2) J^T`` with the Jacobian
    ``J = d(n, e)/d(r, b) = [[cos b, -r sin b], [sin b, r cos b]]`` at the measured ``(r, b)``
    (Bar-Shalom et al. 2001, §1.4.2)::

        R_nn = sigma_r^2 cos^2 b + r^2 sigma_b^2 sin^2 b
        R_ee = sigma_r^2 sin^2 b + r^2 sigma_b^2 cos^2 b
        R_ne = (sigma_r^2 - r^2 sigma_b^2) sin b cos b

    >>> np.round(converted_measurement_covariance(np.array([100.0]), np.array([0.0]), 2.0, 0.01)[0], 3)
    array([[4., 0.],
           [0., 1.]])
    """
    range_ = np.asarray(range_, float)
    cos_b, sin_b = np.cos(bearing), np.sin(bearing)
    var_r = range_sigma * range_sigma
    var_t = (range_ * bearing_sigma) ** 2                      # cross-range variance r^2 sigma_b^2
    R = np.empty(range_.shape + (2, 2))
    R[..., 0, 0] = var_r * cos_b ** 2 + var_t * sin_b ** 2 + MIN_MEASUREMENT_VARIANCE
    R[..., 1, 1] = var_r * sin_b ** 2 + var_t * cos_b ** 2 + MIN_MEASUREMENT_VARIANCE
    R[..., 0, 1] = R[..., 1, 0] = (var_r - var_t) * sin_b * cos_b
    return R


def inverse_2x2(S: np.ndarray) -> np.ndarray:
    """Closed-form inverse ``S^-1 = [[d, -b], [-c, a]] / (ad - bc)`` of stacked 2x2 ``S``.

    The innovation-covariance inverse of both backends (the batched filter's, and filterpy's
    ``KalmanFilter.inv`` hook in the reference), so that they differ only in how the matrix
    products are stacked; also cheaper than ``numpy.linalg.inv`` (docs/measurements.md).

    >>> inverse_2x2(np.array([[[4.0, 2.0], [2.0, 2.0]]]))
    array([[[ 0.5, -0.5],
            [-0.5,  1. ]]])
    """
    det = S[..., 0, 0] * S[..., 1, 1] - S[..., 0, 1] * S[..., 1, 0]
    # [[d, -b], [-c, a]]: both axes reversed, transposed, signed
    adjugate = np.swapaxes(S[..., ::-1, ::-1], -1, -2) * _ADJUGATE_SIGNS
    return adjugate / det[..., None, None]


def _transpose(A: np.ndarray) -> np.ndarray:
    """``A^T`` of every matrix of a stack, C-contiguous (``matmul`` of a stack with a
    transposed view takes a slower path, docs/measurements.md)."""
    return np.ascontiguousarray(np.swapaxes(A, -1, -2))


class BatchedKalmanFilter:
    """Linear Kalman filters of ``n`` slots, stepped together on stacked numpy arrays.

    filterpy's ``KalmanFilter`` equations and names, one axis more: ``x`` has shape
    ``(n, dim_x)``, ``P`` ``(n, dim_x, dim_x)``; ``F`` and ``Q`` of :meth:`predict` are one
    ``(dim_x, dim_x)`` matrix for every slot or a stack ``(n, dim_x, dim_x)`` (one ``dt`` per
    slot), ``R`` of :meth:`update` a stack ``(n, dim_z, dim_z)``; ``H`` is fixed. A boolean
    ``mask`` of shape ``(n,)`` selects the slots a step acts on: the others keep their ``x`` and
    ``P`` bit for bit, and an update leaves them as filterpy's ``update(None)`` (a missed
    detection) does: the prior is the posterior, ``y = 0``. ``update(None)`` misses in every
    slot. After an update, ``y``, ``S``, ``SI`` (= ``S^-1``) and ``K`` hold the updated slots'
    innovation, its covariance and inverse, and the gain.

    Parameters
    ----------
    n, dim_x, dim_z : int
        Number of slots, state and measurement dimensions (``dim_z`` = 2 inverts ``S`` in
        closed form, :func:`inverse_2x2`).
    H : array_like, shape (dim_z, dim_x)
        Measurement matrix.

    >>> kf = BatchedKalmanFilter(2, 4, 2, CV_MEASUREMENT)
    >>> kf.initiate(np.array([True, True]), np.zeros((2, 4)), np.stack([np.eye(4)] * 2))
    >>> kf.predict(cv_transition(1.0), cv_process_noise(1.0, 0.0))
    >>> kf.update(np.array([[2.0, 0.0], [9.0, 9.0]]), np.stack([2.0 * np.eye(2)] * 2),
    ...           mask=np.array([True, False]))        # slot 2: a missed detection
    >>> kf.x
    array([[1. , 0. , 0.5, 0. ],
           [0. , 0. , 0. , 0. ]])
    """

    def __init__(self, n: int, dim_x: int, dim_z: int, H):
        self.H = np.array(H, float)
        if self.H.shape != (dim_z, dim_x):
            raise ValueError(f"H has shape {self.H.shape}, expected {(dim_z, dim_x)}")
        self.x = np.zeros((n, dim_x))
        self.P = np.zeros((n, dim_x, dim_x))
        self.y = np.zeros((n, dim_z))
        self.S = np.zeros((n, dim_z, dim_z))
        self.SI = np.zeros((n, dim_z, dim_z))
        self.K = np.zeros((n, dim_x, dim_z))
        self._HT = np.ascontiguousarray(self.H.T)
        self._I = np.eye(dim_x)
        self._inv = inverse_2x2 if dim_z == 2 else np.linalg.inv

    def initiate(self, mask: np.ndarray, x: np.ndarray, P: np.ndarray) -> None:
        """Start the filters of the ``mask`` slots from ``x`` ``(n, dim_x)``, ``P`` (stacks)."""
        self.x[mask] = x[mask]
        self.P[mask] = P[mask]

    def drop(self, mask: np.ndarray) -> None:
        """Forget the filters of the ``mask`` slots (``x = 0``, ``P = 0``)."""
        self.x[mask] = 0.0
        self.P[mask] = 0.0

    def predict(self, F: np.ndarray, Q: np.ndarray, mask: np.ndarray | None = None) -> None:
        """Propagate the ``mask`` slots (all if None) with transition ``F``, process noise ``Q``."""
        # x = F x
        x = (F @ self.x[..., None])[..., 0]
        # P = F P F^T + Q
        P = F @ self.P @ _transpose(F) + Q
        if mask is None:
            self.x, self.P = x, P
        else:
            np.copyto(self.x, x, where=mask[:, None])
            np.copyto(self.P, P, where=mask[:, None, None])

    def update(self, z: np.ndarray | None, R: np.ndarray | None = None,
               mask: np.ndarray | None = None) -> None:
        """Correct the ``mask`` slots (all if None) with measurements ``z`` ``(n, dim_z)``.

        ``z = None``: a missed detection in every slot, the prediction is kept.
        """
        if z is None:
            self.y[...] = 0.0
            return
        H = self.H
        # y = z - H x
        y = z - (H @ self.x[..., None])[..., 0]
        # PHT = P H^T
        PHT = self.P @ self._HT
        # S = H P H^T + R
        S = H @ PHT + R
        # SI = S^-1
        SI = self._inv(S)
        # K = P H^T S^-1
        K = PHT @ SI
        # x = x + K y
        x = self.x + (K @ y[..., None])[..., 0]
        # I_KH = I - K H
        I_KH = self._I - K @ H
        # P = (I - K H) P (I - K H)^T + K R K^T   (Joseph form)
        P = I_KH @ self.P @ _transpose(I_KH) + K @ R @ _transpose(K)
        if mask is None:
            self.x, self.P, self.y, self.S, self.SI, self.K = x, P, y, S, SI, K
            return
        column, matrix = mask[:, None], mask[:, None, None]
        np.copyto(self.x, x, where=column)
        np.copyto(self.P, P, where=matrix)
        self.y[...] = 0.0
        np.copyto(self.y, y, where=column)
        np.copyto(self.S, S, where=matrix)
        np.copyto(self.SI, SI, where=matrix)
        np.copyto(self.K, K, where=matrix)


class FilterpyKalmanFilters:
    """The reference backend: one filterpy ``KalmanFilter`` per slot, behind the interface of
    :class:`BatchedKalmanFilter` (same arguments and attributes; ``x``, ``P``, ``y``, ``SI``
    mirror the filters' own after every step). A slot has a filter between :meth:`initiate`
    and :meth:`drop`; steps skip slots without one."""

    def __init__(self, n: int, dim_x: int, dim_z: int, H):
        self.H = np.array(H, float)
        self.dim_x, self.dim_z = dim_x, dim_z
        self.filters: list[KalmanFilter | None] = [None] * n
        self.x = np.zeros((n, dim_x))
        self.P = np.zeros((n, dim_x, dim_x))
        self.y = np.zeros((n, dim_z))
        self.SI = np.zeros((n, dim_z, dim_z))

    def _slots(self, mask):
        n = len(self.filters)
        ks = range(n) if mask is None else np.flatnonzero(mask).tolist()
        return [k for k in ks if self.filters[k] is not None]

    def initiate(self, mask: np.ndarray, x: np.ndarray, P: np.ndarray) -> None:
        for k in np.flatnonzero(mask).tolist():
            kf = KalmanFilter(dim_x=self.dim_x, dim_z=self.dim_z)
            kf.x = x[k][:, None].copy()
            kf.P = P[k].copy()
            kf.H = self.H
            kf.inv = inverse_2x2
            self.filters[k] = kf
            self.x[k], self.P[k] = x[k], P[k]

    def drop(self, mask: np.ndarray) -> None:
        for k in np.flatnonzero(mask).tolist():
            self.filters[k] = None
            self.x[k] = 0.0
            self.P[k] = 0.0

    def predict(self, F: np.ndarray, Q: np.ndarray, mask: np.ndarray | None = None) -> None:
        n = len(self.filters)
        F = np.broadcast_to(F, (n, self.dim_x, self.dim_x))
        Q = np.broadcast_to(Q, (n, self.dim_x, self.dim_x))
        for k in self._slots(mask):
            kf = self.filters[k]
            # x = F x,  P = F P F^T + Q
            kf.predict(F=np.array(F[k]), Q=np.array(Q[k]))
            self.x[k], self.P[k] = kf.x[:, 0], kf.P

    def update(self, z: np.ndarray | None, R: np.ndarray | None = None,
               mask: np.ndarray | None = None) -> None:
        detected = (np.zeros(len(self.filters), bool) if z is None
                    else np.ones(len(self.filters), bool) if mask is None else mask)
        for k in self._slots(None):
            kf = self.filters[k]
            if detected[k]:
                kf.R = np.array(R[k])
                # y = z - H x, S = H P H^T + R, K = P H^T S^-1, x = x + K y,
                # P = (I - K H) P (I - K H)^T + K R K^T
                kf.update(np.array(z[k]))
                self.SI[k] = kf.SI
            else:
                # missed detection: the prior is the posterior
                kf.update(None)
            self.x[k], self.P[k], self.y[k] = kf.x[:, 0], kf.P, kf.y[:, 0]


#: Filter implementations selectable with ``ArpaTracker(filter_backend=...)``.
FILTER_BACKENDS = {"batched": BatchedKalmanFilter, "filterpy": FilterpyKalmanFilters}
