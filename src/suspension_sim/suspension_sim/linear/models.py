"""Linear vehicle models in second-order form (state space: :mod:`.systems`).

One builder, :func:`linear_vehicle_model`, covers the quarter car (body heave
only), the half car (heave and pitch) and the full car (heave, pitch and roll):
a rigid body on suspension corners, each corner an unsprung mass on a tyre
(spring ``k_t`` and damper ``c_t``) carrying a spring ``k``, a damper ``c`` and
an inerter ``b`` in parallel up to the body (Verros et al. 2005, eq. 1; the
inerter as in Eltaeb and Esmaio; half car as in Klockiewicz et al. 2019; 7-DOF full car as in the
Semar-T paper).

Conventions (``docs/architecture.md``, ISO 8855 axes): x forward, y left, z up;
displacements from static equilibrium; pitch ``theta`` positive nose down and
roll ``phi`` positive left side up, so the body point above a corner at
``(x_i, y_i)`` moves by ``z - x_i * theta + y_i * phi``. Suspension travel is
``z_body_corner - z_wheel`` (negative in compression). The dynamic tyre force is
the change of the road's upward force on the wheel,
``k_t (z_road - z_wheel) + c_t (zdot_road - zdot_wheel)`` (positive = more load).

Equations of motion ``M q'' + C q' + K q = K_r z_r + C_r z_r'`` with
``q = [body dofs, wheel heights]`` and ``z_r`` the road height under each wheel.
The state is ``x = [q, q']``, the inputs ``u = [z_r, z_r']`` (road height and
rate under each wheel, in wheel order), so that ``x' = A x + B u``,
``y = C x + D u``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from suspension_sim.linear.systems import StateSpace, first_order, state_space_from_model
from suspension_sim.model.vehicle import GRAVITY_MPS2

#: gravity used by default in normalisations (the vehicle model's default), m/s^2
G_MPS2 = GRAVITY_MPS2

BODY_DOFS = {
    "quarter": ("heave",),
    "half": ("heave", "pitch"),
    "full": ("heave", "pitch", "roll"),
}


@dataclass(frozen=True)
class ModelCorner:
    """One linear suspension corner.

    Attributes
    ----------
    name : str
        Corner name (``"corner"``, ``"front"``, ``"fl"``, ...).
    x_m, y_m : float
        Position of the wheel relative to the body centre of gravity, m
        (x forward, y left).
    track : str
        Name of the wheel track the corner runs on (``"left"``, ``"right"``,
        ``"centre"``). Wheels on one track see the same road, delayed.
    unsprung_mass_kg, k_npm, c_nspm, b_kg, tyre_k_npm, tyre_c_nspm : float
        Unsprung mass, suspension spring rate, damper rate, inerter inertance
        (kg, force ``b (zdd_body - zdd_wheel)``), tyre stiffness and tyre damping.
    skyhook_c_nspm, groundhook_c_nspm : float
        Anchored dampers of the ideal sky-hook car (Verros et al. 2005, Fig. 1(c)):
        ``-c_sky zdot_body`` on the body above the corner, and ``c_g`` beside the tyre
        damper (in the contact force, eq. 4).
    suffix : str or None
        Suffix of the corner's signal names (``travel<suffix>``); by default
        none for a quarter car and ``_<name>`` otherwise. Vehicles built from
        :mod:`suspension_sim.model.vehicle` use its CSV suffixes (``_f``, ``_fl``, ...).
    """

    name: str
    x_m: float
    y_m: float
    track: str
    unsprung_mass_kg: float
    k_npm: float
    c_nspm: float
    tyre_k_npm: float
    tyre_c_nspm: float = 0.0
    b_kg: float = 0.0
    suffix: str | None = None
    skyhook_c_nspm: float = 0.0
    groundhook_c_nspm: float = 0.0

    def signal_suffix(self, n_corners: int) -> str:
        """Suffix of this corner's signal names: ``suffix`` if set, else ``""`` for a
        single corner and ``"_<name>"`` otherwise."""
        if self.suffix is not None:
            return self.suffix
        return "" if n_corners == 1 else f"_{self.name}"


@dataclass(frozen=True)
class LinearModel:
    """A linear vehicle in second-order form ``M q'' + C q' + K q = K_r z_r + C_r z_r'``.

    Attributes
    ----------
    M, C, K : ndarray, shape (ndof, ndof)
        Mass (with inerters), damping and stiffness matrices.
    K_r, C_r : ndarray, shape (ndof, nw)
        Road stiffness and damping input matrices (tyres).
    dof_names : tuple of str
        ``body_heave``, ``body_pitch``, ``body_roll`` (those present) then
        ``wheel_<corner>``.
    body_dofs : tuple of str
        The body degrees of freedom, a subset of heave, pitch, roll.
    corners : tuple of ModelCorner
    body_mass_kg : float
    pitch_inertia_kgm2, roll_inertia_kgm2 : float
    E_travel : ndarray, shape (nw, ndof)
        Row i gives the suspension travel of corner i: ``travel = E_travel @ q``.
    T_body : ndarray, shape (nw, nbody)
        Row i gives the body height above corner i from the body dofs.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    K_r: np.ndarray
    C_r: np.ndarray
    dof_names: tuple[str, ...]
    body_dofs: tuple[str, ...]
    corners: tuple[ModelCorner, ...]
    body_mass_kg: float
    pitch_inertia_kgm2: float
    roll_inertia_kgm2: float
    E_travel: np.ndarray
    T_body: np.ndarray

    @property
    def n_dof(self) -> int:
        return self.M.shape[0]

    @property
    def n_wheels(self) -> int:
        return len(self.corners)

    def state_space(self, outputs: Sequence[str] | None = None) -> StateSpace:
        """State-space form; see :func:`state_space_from_model`."""
        return state_space_from_model(self, outputs)


def _check_positive(name: str, value: float, allow_zero: bool = False) -> float:
    value = float(value)
    ok = value >= 0.0 if allow_zero else value > 0.0
    if not (ok and np.isfinite(value)):
        limit = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"linear model '{name}': {value!r} is not allowed (must be {limit})")
    return value


def travel_rows(T: np.ndarray) -> np.ndarray:
    """Rows ``E_i = [T_i, -e_i]`` with ``travel_i = E_i q`` from the body rows ``T`` (nw, nb)."""
    nw, nb = T.shape
    E = np.zeros((nw, nb + nw))
    E[:, :nb] = T
    E[np.arange(nw), nb + np.arange(nw)] = -1.0
    return E


def mass_matrix_of(T, inertia, mu, b):
    """``M = diag(inertia, mu) + sum_i b_i E_i^T E_i`` (:func:`second_order_matrices`).

    ``T`` (nw, nb) body rows, ``inertia`` (..., nb), ``mu`` and inerters ``b`` (..., nw).
    """
    nw, nb = T.shape
    n = nb + nw
    E = travel_rows(T)
    inertia = np.asarray(inertia, dtype=float)
    mu, b = np.broadcast_arrays(np.asarray(mu, dtype=float), np.asarray(b, dtype=float))
    M = np.zeros(np.broadcast_shapes(mu.shape[:-1], inertia.shape[:-1]) + (n, n))
    idx = np.arange(n)
    M[..., idx[:nb], idx[:nb]] = inertia
    M[..., idx[nb:], idx[nb:]] = mu
    for i in range(nw):
        M = M + b[..., i, None, None] * np.outer(E[i], E[i])
    return M


def second_order_matrices(T, inertia, mu, b, k, c, kt, ct, csky, cg):
    """``M, C, K, K_r, C_r`` of a rigid body on corners: the one builder of these matrices.

    Used by :func:`linear_vehicle_model` (hence by ``kernel_params.mass_matrix``, whose
    inverse the kernels pack) and, with leading design dimensions, by
    :func:`quarter_car_state_space_batch`. The elements are those of
    :mod:`suspension_sim.model.elements` with linear coefficients (docs/linear-analysis.md):
    ``M = diag(inertia, mu) + sum b_i E_i^T E_i``,
    ``C = sum c_i E_i^T E_i + sum csky_i T_i^T T_i + diag(0, ct + cg)``,
    ``K = sum k_i E_i^T E_i + diag(0, kt)``, ``K_r = [0; diag(kt)]``, ``C_r = [0; diag(ct + cg)]``.

    Parameters
    ----------
    T : ndarray, shape (nw, nb)
        Body rows: ``z_body_corner_i = T_i q_body``.
    inertia : array_like, shape (..., nb)
        Body mass and inertias of the body degrees of freedom.
    mu, b, k, c, kt, ct, csky, cg : array_like, shape (..., nw)
        Per corner: unsprung mass, inerter, spring, damper, tyre stiffness and damping,
        sky-hook and ground-hook dampers (SI units); leading dimensions broadcast.
    """
    nw, nb = T.shape
    n = nb + nw
    E = travel_rows(T)
    M = mass_matrix_of(T, inertia, mu, b)
    arrs = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (mu, b, k, c, kt, ct, csky,
                                                                        cg)))  # fmt: skip
    mu, b, k, c, kt, ct, csky, cg = arrs
    inertia = np.asarray(inertia, dtype=float)
    batch = M.shape[:-2]
    C = np.zeros(batch + (n, n))
    K = np.zeros(batch + (n, n))
    K_r = np.zeros(batch + (n, nw))
    C_r = np.zeros(batch + (n, nw))
    for i in range(nw):
        Ei = np.outer(E[i], E[i])
        C += c[..., i, None, None] * Ei
        K += k[..., i, None, None] * Ei
        C[..., :nb, :nb] += csky[..., i, None, None] * np.outer(T[i], T[i])
        w = nb + i
        ctg = ct[..., i] + cg[..., i]
        K[..., w, w] += kt[..., i]
        C[..., w, w] += ctg
        K_r[..., w, i] = kt[..., i]
        C_r[..., w, i] = ctg
    return M, C, K, K_r, C_r


#: Per-corner values of :class:`ModelCorner`, whether 0 is allowed, in check order.
_CORNER_CHECKS = (
    ("unsprung_mass_kg", False),
    ("k_npm", True),
    ("c_nspm", True),
    ("b_kg", True),
    ("tyre_k_npm", False),
    ("tyre_c_nspm", True),
    ("skyhook_c_nspm", True),
    ("groundhook_c_nspm", True),
)


def _check_model_inputs(m_body, iyy, ixx, body_dofs, corners):
    """Arguments of :func:`linear_vehicle_model`, checked: ``body_dofs``, ``corners`` (as
    tuples) and the body mass and inertias (as floats)."""
    body_dofs = tuple(body_dofs)
    allowed = set(BODY_DOFS.values())
    if body_dofs not in allowed:
        raise ValueError(
            f"linear model 'body_dofs': {body_dofs!r} is not allowed "
            "(must be ('heave',), ('heave', 'pitch') or ('heave', 'pitch', 'roll'))"
        )
    corners = tuple(corners)
    if not corners:
        raise ValueError("linear model 'corners': () is not allowed (need at least one corner)")
    m_body = _check_positive("body_mass_kg", m_body)
    iyy = _check_positive("pitch_inertia_kgm2", iyy, allow_zero=True)
    ixx = _check_positive("roll_inertia_kgm2", ixx, allow_zero=True)
    if "pitch" in body_dofs:
        _check_positive("pitch_inertia_kgm2", iyy)
    if "roll" in body_dofs:
        _check_positive("roll_inertia_kgm2", ixx)
    for i, cn in enumerate(corners):
        for key, allow_zero in _CORNER_CHECKS:
            _check_positive(f"corners[{i}].{key}", getattr(cn, key), allow_zero=allow_zero)
    return body_dofs, corners, m_body, iyy, ixx


def _add_anti_roll(K: np.ndarray, corners, E: np.ndarray, bars) -> None:
    """Add anti-roll bars ``(i, j, k_phi)`` to ``K`` in place: ``k_phi d d^T`` with
    ``d = (E_i - E_j) / (y_i - y_j)`` (the roll angle of the two corners' travels)."""
    for i, j, k_phi in bars:
        _check_positive("anti_roll_nm_per_rad", k_phi, allow_zero=True)
        span = float(corners[i].y_m - corners[j].y_m)
        if span == 0.0:
            raise ValueError(
                f"linear model 'anti_roll_nm_per_rad': corners {i} and {j} are not allowed "
                "(they must be on opposite sides)"
            )
        d = (E[i] - E[j]) / span
        K += k_phi * np.outer(d, d)


def linear_vehicle_model(
    body_mass_kg: float,
    corners: Sequence[ModelCorner],
    pitch_inertia_kgm2: float = 0.0,
    roll_inertia_kgm2: float = 0.0,
    body_dofs: Sequence[str] = ("heave",),
    anti_roll_nm_per_rad: Sequence[tuple[int, int, float]] = (),
) -> LinearModel:
    """Assemble ``M``, ``C``, ``K``, ``K_r``, ``C_r`` of a rigid body on linear corners.

    Parameters
    ----------
    body_mass_kg : float
        Sprung mass, kg.
    corners : sequence of ModelCorner
        The corners; their order is the wheel order of every matrix and signal.
    pitch_inertia_kgm2, roll_inertia_kgm2 : float
        Body inertias about the CG (needed if pitch / roll are body dofs).
    body_dofs : sequence of str
        ``("heave",)`` (quarter car), ``("heave", "pitch")`` (half car) or
        ``("heave", "pitch", "roll")`` (full car).
    anti_roll_nm_per_rad : sequence of (i, j, k_phi)
        Optional anti-roll bars between corners ``i`` (left) and ``j`` (right):
        a torsion stiffness ``k_phi`` (N m/rad) on the difference of their
        travels divided by the distance between them.

    Returns
    -------
    LinearModel

    Notes
    -----
    Each corner contributes the travel row ``E_i = [T_i, -e_i]`` with
    ``T_i = [1, -x_i, y_i]`` (restricted to the body dofs), so that
    ``K = sum k_i E_i^T E_i + sum k_ti e_i e_i^T`` and likewise ``C`` (with
    ``c_i``, ``c_ti + c_gi`` and the sky-hook ``c_sky,i T_i^T T_i``) and
    ``M = diag(m, I_yy, I_xx, m_u) + sum b_i E_i^T E_i``. These are the elements of
    the kernels (:mod:`suspension_sim.model.elements`) with their linear coefficients;
    :func:`suspension_sim.model.kernel_params.pack_vehicle` packs the inverse of this ``M``.
    """
    body_dofs, corners, m_body, iyy, ixx = _check_model_inputs(
        body_mass_kg, pitch_inertia_kgm2, roll_inertia_kgm2, body_dofs, corners
    )
    nb = len(body_dofs)
    nw = len(corners)
    T = np.zeros((nw, nb))
    for i, cn in enumerate(corners):
        row = {"heave": 1.0, "pitch": -float(cn.x_m), "roll": float(cn.y_m)}
        T[i] = [row[d] for d in body_dofs]
    inertia = {"heave": m_body, "pitch": iyy, "roll": ixx}
    field_names = ("unsprung_mass_kg", "b_kg", "k_npm", "c_nspm", "tyre_k_npm", "tyre_c_nspm",
                   "skyhook_c_nspm", "groundhook_c_nspm")  # fmt: skip
    per_corner = [np.array([getattr(cn, f) for cn in corners], dtype=float) for f in field_names]
    M, C, K, K_r, C_r = second_order_matrices(
        T, np.array([inertia[d] for d in body_dofs]), *per_corner
    )
    E = travel_rows(T)
    _add_anti_roll(K, corners, E, anti_roll_nm_per_rad)

    dof_names = tuple(f"body_{d}" for d in body_dofs) + tuple(f"wheel_{c.name}" for c in corners)
    return LinearModel(
        M=M,
        C=C,
        K=K,
        K_r=K_r,
        C_r=C_r,
        dof_names=dof_names,
        body_dofs=body_dofs,
        corners=corners,
        body_mass_kg=m_body,
        pitch_inertia_kgm2=iyy,
        roll_inertia_kgm2=ixx,
        E_travel=E,
        T_body=T,
    )


def quarter_car_model(
    sprung_mass_kg: float,
    unsprung_mass_kg: float,
    k_npm: float,
    c_nspm: float,
    tyre_k_npm: float,
    tyre_c_nspm: float = 0.0,
    b_kg: float = 0.0,
    name: str = "corner",
) -> LinearModel:
    """Linear quarter car (Verros et al. 2005, eq. 1), with tyre damping and an inerter.

    In Verros' notation ``m1 = unsprung_mass_kg``, ``m2 = sprung_mass_kg``,
    ``k1 = tyre_k_npm``, ``c1 = tyre_c_nspm``, ``k2 = k_npm``, ``c2 = c_nspm``.
    """
    corner = ModelCorner(
        name=name,
        x_m=0.0,
        y_m=0.0,
        track="centre",
        unsprung_mass_kg=unsprung_mass_kg,
        k_npm=k_npm,
        c_nspm=c_nspm,
        tyre_k_npm=tyre_k_npm,
        tyre_c_nspm=tyre_c_nspm,
        b_kg=b_kg,
    )
    return linear_vehicle_model(sprung_mass_kg, [corner], body_dofs=("heave",))


def half_car_model(
    body_mass_kg: float,
    pitch_inertia_kgm2: float,
    a_m: float,
    b_m: float,
    front: dict,
    rear: dict,
) -> LinearModel:
    """Linear half car (bounce and pitch; Klockiewicz et al. 2019): front axle ``a_m`` ahead of the
    CG, rear axle ``b_m`` behind it.

    ``front`` and ``rear`` are keyword dictionaries of :class:`ModelCorner`
    (``unsprung_mass_kg``, ``k_npm``, ``c_nspm``, ``tyre_k_npm``, optional
    ``tyre_c_nspm``, ``b_kg``).
    """
    a = _check_positive("a_m", a_m)
    b = _check_positive("b_m", b_m)
    corners = [
        ModelCorner(name="front", x_m=a, y_m=0.0, track="centre", suffix="_f", **front),
        ModelCorner(name="rear", x_m=-b, y_m=0.0, track="centre", suffix="_r", **rear),
    ]
    return linear_vehicle_model(
        body_mass_kg, corners, pitch_inertia_kgm2=pitch_inertia_kgm2, body_dofs=("heave", "pitch")
    )


def full_car_model(
    body_mass_kg: float,
    pitch_inertia_kgm2: float,
    roll_inertia_kgm2: float,
    a_m: float,
    b_m: float,
    track_front_m: float,
    track_rear_m: float,
    corners: dict[str, dict],
    anti_roll_front_nm_per_rad: float = 0.0,
    anti_roll_rear_nm_per_rad: float = 0.0,
) -> LinearModel:
    """Linear 7-DOF full car (the Semar-T paper): heave, pitch, roll and four wheels.

    ``corners`` maps ``fl``, ``fr``, ``rl``, ``rr`` to keyword dictionaries of :class:`ModelCorner`.
    """
    a = _check_positive("a_m", a_m)
    b = _check_positive("b_m", b_m)
    tf = _check_positive("track_front_m", track_front_m)
    tr = _check_positive("track_rear_m", track_rear_m)
    pos = {
        "fl": (a, tf / 2, "left"),
        "fr": (a, -tf / 2, "right"),
        "rl": (-b, tr / 2, "left"),
        "rr": (-b, -tr / 2, "right"),
    }
    missing = set(pos) - set(corners)
    if missing:
        raise ValueError(
            f"full car 'corners': {sorted(corners)!r} is not allowed "
            f"(must name fl, fr, rl, rr; missing {sorted(missing)})"
        )
    cl = [
        ModelCorner(
            name=n, x_m=pos[n][0], y_m=pos[n][1], track=pos[n][2], suffix=f"_{n}", **corners[n]
        )
        for n in pos
    ]
    arb = []
    if anti_roll_front_nm_per_rad:
        arb.append((0, 1, anti_roll_front_nm_per_rad))
    if anti_roll_rear_nm_per_rad:
        arb.append((2, 3, anti_roll_rear_nm_per_rad))
    return linear_vehicle_model(
        body_mass_kg,
        cl,
        pitch_inertia_kgm2=pitch_inertia_kgm2,
        roll_inertia_kgm2=roll_inertia_kgm2,
        body_dofs=("heave", "pitch", "roll"),
        anti_roll_nm_per_rad=arb,
    )


_TRACK_NAMES = {0: "left", 1: "right"}
#: Coefficients a vehicle's linear corner and :class:`ModelCorner` name alike.
_SAME_NAMED_COEFFICIENTS = (
    "unsprung_mass_kg",
    "k_npm",
    "c_nspm",
    "tyre_k_npm",
    "tyre_c_nspm",
    "skyhook_c_nspm",
    "groundhook_c_nspm",
)


def linear_model(vehicle, *, linearise: bool = False) -> LinearModel:
    """:class:`LinearModel` of a :class:`suspension_sim.model.vehicle.Vehicle`.

    Parameters
    ----------
    vehicle : Vehicle or LinearModel
        A loaded vehicle (``load_vehicle("verros2005")``); a LinearModel is
        returned unchanged.
    linearise : bool
        Passed to :meth:`Vehicle.linear_corner`: False (default) refuses
        nonlinear springs and dampers with a ``ValueError``; True uses the
        tangent spring rate at static equilibrium and the mean damper
        coefficient.

    Notes
    -----
    The tyre is taken as always in contact (``lift_off`` is ignored), as in
    every linear analysis; corners keep the vehicle's order and CSV suffixes.
    """
    if isinstance(vehicle, LinearModel):
        return vehicle
    model = vehicle.model
    lin = vehicle.linear_corners(linearise=linearise)
    pos = vehicle.corner_positions_m()
    tracks = vehicle.corner_tracks()
    corners = []
    for i, (name, sfx, lc) in enumerate(
        zip(vehicle.corner_names, vehicle.corner_suffixes, lin, strict=True)
    ):
        track = "centre" if model != "full" else _TRACK_NAMES[int(tracks[i])]
        corners.append(
            ModelCorner(
                name=name,
                x_m=float(pos[i, 0]),
                y_m=float(pos[i, 1]),
                track=track,
                b_kg=lc.inerter_kg,
                suffix=sfx,
                **{key: getattr(lc, key) for key in _SAME_NAMED_COEFFICIENTS},
            )
        )
    b = vehicle.body
    return linear_vehicle_model(
        b.mass_kg,
        corners,
        pitch_inertia_kgm2=b.pitch_inertia_kgm2,
        roll_inertia_kgm2=b.roll_inertia_kgm2,
        body_dofs=BODY_DOFS[model],
    )


#: outputs of :func:`quarter_car_state_space_batch`, in order
QUARTER_BATCH_OUTPUTS = ("body_acc", "travel", "tyre_force", "travel_rate", "wheel_acc")


def _check_quarter_batch(arrs) -> None:
    """The broadcast arrays of :func:`quarter_car_state_space_batch`: finite, positive (the
    damper, tyre damper, inerter and anchored dampers may be 0)."""
    names = ("sprung_mass_kg", "unsprung_mass_kg", "k_npm", "c_nspm", "tyre_k_npm")
    for name, a in zip(names, arrs[:5], strict=True):
        if not np.all(np.isfinite(a)) or np.any(a < 0) or (name != "c_nspm" and np.any(a <= 0)):
            bad = a[~(np.isfinite(a) & (a > 0 if name != "c_nspm" else a >= 0))].ravel()[0]
            limit = ">= 0" if name == "c_nspm" else "> 0"
            raise ValueError(f"quarter car '{name}': {bad!r} is not allowed (must be {limit})")
    rest = ("tyre_c_nspm", "b_kg", "skyhook_c_nspm", "groundhook_c_nspm")
    for name, a in zip(rest, arrs[5:], strict=True):
        if not np.all(np.isfinite(a) & (a >= 0)):
            bad = a[~(np.isfinite(a) & (a >= 0))].ravel()[0]
            raise ValueError(f"quarter car '{name}': {bad!r} is not allowed (must be >= 0)")


def quarter_car_state_space_batch(
    sprung_mass_kg,
    unsprung_mass_kg,
    k_npm,
    c_nspm,
    tyre_k_npm,
    tyre_c_nspm=0.0,
    b_kg=0.0,
    skyhook_c_nspm=0.0,
    groundhook_c_nspm=0.0,
) -> StateSpace:
    """Batched state space of many quarter-car designs at once (the optimiser's fast path).

    Parameters are arrays broadcast against each other (shape ``S``); the result
    has ``A`` (S..., 4, 4), ``B`` (S..., 4, 2), ``C``/``D`` with the outputs
    :data:`QUARTER_BATCH_OUTPUTS`, and the same states, inputs and equations as
    :func:`quarter_car_model` + :func:`state_space_from_model` (Verros et al.
    2005, eq. 1, inerter as in Eltaeb and Esmaio, the anchored dampers of Fig. 1(c)).
    """
    given = (sprung_mass_kg, unsprung_mass_kg, k_npm, c_nspm, tyre_k_npm, tyre_c_nspm, b_kg,
             skyhook_c_nspm, groundhook_c_nspm)  # fmt: skip
    arrs = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in given))
    _check_quarter_batch(arrs)
    ms, mu, k, c, kt, ct0, b, csky, cg = arrs
    shape = ms.shape
    M, Cm, K, Kr, Cr = second_order_matrices(
        np.ones((1, 1)), ms[..., None], *(a[..., None] for a in (mu, b, k, c, kt, ct0, csky, cg))
    )
    A, B = first_order(M, Cm, K, Kr, Cr)
    ct = Cr[..., 1, 0]  # tyre damper and ground hook side by side (eq. 4)
    C = np.zeros(shape + (5, 4))
    D = np.zeros(shape + (5, 2))
    C[..., 0, :] = A[..., 2, :]
    D[..., 0, :] = B[..., 2, :]
    C[..., 1, 0], C[..., 1, 1] = 1.0, -1.0
    C[..., 2, 1], C[..., 2, 3] = -kt, -ct
    D[..., 2, 0], D[..., 2, 1] = kt, ct
    C[..., 3, 2], C[..., 3, 3] = 1.0, -1.0
    C[..., 4, :] = A[..., 3, :]
    D[..., 4, :] = B[..., 3, :]
    states = ("z_body_heave", "z_wheel_corner", "zdot_body_heave", "zdot_wheel_corner")
    inputs = ("z_road_corner", "zdot_road_corner")
    return StateSpace(
        A, B, C, D, states, inputs, QUARTER_BATCH_OUTPUTS, ("corner",), np.zeros(1), ("centre",)
    )
