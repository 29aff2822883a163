"""Linear vehicles in state-space form ``x' = A x + B u``, ``y = C x + D u``, named signals.

The state is ``x = [q, q']`` of a second-order model ``M q'' + C q' + K q = K_r z_r + C_r z_r'``
(:mod:`suspension_sim.linear.models`), the inputs ``u = [z_r, z_r']`` (road height and rate
under each wheel, in wheel order). Matrices may carry leading batch dimensions (one system
per design).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class StateSpace:
    """Continuous-time ``x' = A x + B u``, ``y = C x + D u`` with named signals.

    Matrices may carry leading batch dimensions (one system per design):
    ``A`` (..., n, n), ``B`` (..., n, m), ``C`` (..., p, n), ``D`` (..., p, m).

    Attributes
    ----------
    state_names, input_names, output_names : tuple of str
        Names with units implied by the prefix: ``z_*`` m, ``zdot_*`` m/s,
        ``*_acc*`` m/s^2 (rad/s^2 for pitch/roll), ``travel_*`` m,
        ``travel_rate_*`` m/s, ``tyre_force_*`` N, ``pitch``/``roll`` rad.
    wheel_names : tuple of str
        Corner names; inputs ``z_road_<w>`` then ``zdot_road_<w>``.
    wheel_x_m : ndarray, shape (nw,)
        Longitudinal wheel positions (m, forward of the CG); the wheel with the
        largest ``x`` leads, the others see its road ``(x_lead - x_i)/v`` later.
    wheel_tracks : tuple of str
        Track of each wheel.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    wheel_names: tuple[str, ...] = field(default=())
    wheel_x_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wheel_tracks: tuple[str, ...] = field(default=())

    @property
    def n_wheels(self) -> int:
        return len(self.wheel_names)

    @property
    def tracks(self) -> tuple[str, ...]:
        """Distinct tracks, in order of first appearance."""
        return tuple(dict.fromkeys(self.wheel_tracks))

    def output_index(self, name: str) -> int:
        """Index of output ``name``; ``ValueError`` listing the outputs if absent."""
        try:
            return self.output_names.index(name)
        except ValueError:
            raise ValueError(
                f"output {name!r} is not allowed (must be one of {', '.join(self.output_names)})"
            ) from None

    def select_outputs(self, names: Sequence[str]) -> StateSpace:
        """The same system with only the outputs ``names`` (in that order)."""
        idx = [self.output_index(n) for n in names]
        return StateSpace(
            self.A,
            self.B,
            self.C[..., idx, :],
            self.D[..., idx, :],
            self.state_names,
            self.input_names,
            tuple(names),
            self.wheel_names,
            self.wheel_x_m,
            self.wheel_tracks,
        )

    def to_scipy(self):
        """``scipy.signal.StateSpace`` of an unbatched system."""
        from scipy.signal import StateSpace as ScipyStateSpace

        if self.A.ndim != 2:
            raise ValueError(f"state space 'A': shape {self.A.shape} is batched (need 2-D)")
        return ScipyStateSpace(self.A, self.B, self.C, self.D)


def first_order(M, C, K, K_r, C_r) -> tuple[np.ndarray, np.ndarray]:
    """``A, B`` of ``x = [q, q']``, ``u = [z_r, z_r']`` from the second-order matrices.

    ``A = [[0, I], [-M^-1 K, -M^-1 C]]``, ``B = [[0, 0], [M^-1 K_r, M^-1 C_r]]``; leading
    (design) dimensions broadcast.
    """
    nd, nw = K_r.shape[-2:]
    batch = M.shape[:-2]
    Minv = np.linalg.inv(M)
    A = np.zeros(batch + (2 * nd, 2 * nd))
    A[..., :nd, nd:] = np.eye(nd)
    A[..., nd:, :nd] = -Minv @ K
    A[..., nd:, nd:] = -Minv @ C
    B = np.zeros(batch + (2 * nd, 2 * nw))
    B[..., nd:, :nw] = Minv @ K_r
    B[..., nd:, nw:] = Minv @ C_r
    return A, B


def _unit_row(n: int, j: int) -> np.ndarray:
    row = np.zeros(n)
    row[j] = 1.0
    return row


def _output_rows(model, A: np.ndarray, B: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``(C row, D row)`` of every output of :func:`state_space_from_model`, in order."""
    nd, nw, nb = model.n_dof, model.n_wheels, len(model.body_dofs)
    acc_C, acc_D = A[nd:], B[nd:]  # q'' = acc_C x + acc_D u
    zero_d = np.zeros(2 * nw)
    sfx = [c.signal_suffix(nw) for c in model.corners]
    dof_idx = {d: i for i, d in enumerate(model.body_dofs)}
    rows: dict[str, tuple[np.ndarray, np.ndarray]] = {"body_acc": (acc_C[0], acc_D[0])}
    for d in ("pitch", "roll"):
        if d in dof_idx:
            rows[f"{d}_acc"] = (acc_C[dof_idx[d]], acc_D[dof_idx[d]])
    if nw > 1:
        for i, n in enumerate(sfx):
            rows[f"body_acc{n}"] = (model.T_body[i] @ acc_C[:nb], model.T_body[i] @ acc_D[:nb])
    for i, n in enumerate(sfx):
        rows[f"travel{n}"] = (np.concatenate([model.E_travel[i], np.zeros(nd)]), zero_d)
    for i, n in enumerate(sfx):
        rows[f"travel_rate{n}"] = (np.concatenate([np.zeros(nd), model.E_travel[i]]), zero_d)
    for i, (n, cn) in enumerate(zip(sfx, model.corners, strict=True)):
        ct = cn.tyre_c_nspm + cn.groundhook_c_nspm  # the contact force of eq. 4
        c_row = np.zeros(2 * nd)
        c_row[nb + i] = -cn.tyre_k_npm
        c_row[nd + nb + i] = -ct
        d_row = np.zeros(2 * nw)
        d_row[i] = cn.tyre_k_npm
        d_row[nw + i] = ct
        rows[f"tyre_force{n}"] = (c_row, d_row)
    for i, n in enumerate(sfx):
        rows[f"wheel_acc{n}"] = (acc_C[nb + i], acc_D[nb + i])
    disp_names = {"heave": "body_z", "pitch": "pitch", "roll": "roll"}
    for d, j in dof_idx.items():
        rows[disp_names[d]] = (_unit_row(2 * nd, j), zero_d)
    for i, n in enumerate(sfx):
        rows[f"wheel_z{n}"] = (_unit_row(2 * nd, nb + i), zero_d)
    return rows


def state_space_from_model(model, outputs: Sequence[str] | None = None) -> StateSpace:
    """State-space matrices of a :class:`~suspension_sim.linear.models.LinearModel`.

    States ``z_<dof>`` then ``zdot_<dof>`` (``z_body_heave``, ``z_body_pitch``
    [rad], ..., ``z_wheel_<corner>``); inputs ``z_road_<corner>`` (m) then
    ``zdot_road_<corner>`` (m/s).

    Outputs (all available by default, or the subset ``outputs``):

    - ``body_acc`` heave acceleration at the CG, m/s^2; ``pitch_acc``,
      ``roll_acc`` rad/s^2 (when those dofs exist);
    - ``body_acc<sfx>``: vertical body acceleration above each corner
      (only when there is more than one corner);
    - ``travel<sfx>`` m, ``travel_rate<sfx>`` m/s;
    - ``tyre_force<sfx>``: dynamic tyre force, N;
    - ``wheel_acc<sfx>`` m/s^2;
    - ``body_z`` m, ``pitch`` rad, ``roll`` rad, ``wheel_z<sfx>`` m.

    ``<sfx>`` is each corner's
    :meth:`~suspension_sim.linear.models.ModelCorner.signal_suffix` (none for a quarter
    car; ``_f``/``_r`` and ``_fl``... for vehicles from :mod:`suspension_sim.model.vehicle`).
    """
    A, B = first_order(model.M, model.C, model.K, model.K_r, model.C_r)
    rows = _output_rows(model, A, B)
    names = [c.name for c in model.corners]

    if outputs is None:
        outputs = list(rows)
    for o in outputs:
        if o not in rows:
            raise ValueError(f"output {o!r} is not allowed (must be one of {', '.join(rows)})")
    Cy = np.array([rows[o][0] for o in outputs])
    Dy = np.array([rows[o][1] for o in outputs])
    state_names = tuple(f"z_{d}" for d in model.dof_names) + tuple(
        f"zdot_{d}" for d in model.dof_names
    )
    input_names = tuple(f"z_road_{n}" for n in names) + tuple(f"zdot_road_{n}" for n in names)
    return StateSpace(
        A=A,
        B=B,
        C=Cy,
        D=Dy,
        state_names=state_names,
        input_names=input_names,
        output_names=tuple(outputs),
        wheel_names=tuple(names),
        wheel_x_m=np.array([c.x_m for c in model.corners], dtype=float),
        wheel_tracks=tuple(c.track for c in model.corners),
    )


def stack_state_spaces(systems: Sequence[StateSpace]) -> StateSpace:
    """Stack systems with identical signal names into one batched :class:`StateSpace`.

    The result has ``A`` of shape (ndesign, n, n) etc.; every stationary-response
    function accepts it and returns one result per design.
    """
    systems = list(systems)
    if not systems:
        raise ValueError("stack_state_spaces 'systems': [] is not allowed (need at least one)")
    s0 = systems[0]
    for i, s in enumerate(systems[1:], 1):
        if (
            s.state_names != s0.state_names
            or s.input_names != s0.input_names
            or s.output_names != s0.output_names
            or s.wheel_tracks != s0.wheel_tracks
            or not np.array_equal(s.wheel_x_m, s0.wheel_x_m)
        ):
            raise ValueError(
                f"stack_state_spaces 'systems[{i}]': signals or wheel geometry differ from "
                "systems[0] (must be identical)"
            )
    return StateSpace(
        A=np.stack([s.A for s in systems]),
        B=np.stack([s.B for s in systems]),
        C=np.stack([s.C for s in systems]),
        D=np.stack([s.D for s in systems]),
        state_names=s0.state_names,
        input_names=s0.input_names,
        output_names=s0.output_names,
        wheel_names=s0.wheel_names,
        wheel_x_m=s0.wheel_x_m,
        wheel_tracks=s0.wheel_tracks,
    )
