"""Packing of a :class:`~suspension_sim.model.vehicle.Vehicle` into the float64 array of the
kernels.

One vehicle is one row ``p`` of length :data:`N_PARAMS`; a population of designs
is a 2-D array of such rows (:func:`pack_vehicles`). The layout (see also
docs/models.md, "Batch packing"):

======================== ==============================================================
columns                  meaning
======================== ==============================================================
``P_NB``, ``P_NC``       body degrees of freedom (1, 2, 3) and corners (1, 2, 4)
``P_MASS .. P_IXX``      body mass, pitch and roll inertia
``P_WHEELBASE``          a + b, m (rear wheels see the road this much later)
``P_SKYHOOK``            1.0 if a corner has a sky-hook damper (``C_CSKY != 0``), else 0.0:
                         the scalar kernels skip the sky-hook terms of other cars
``P_MINV ..``            inverse mass matrix, ``N_DOF_MAX x N_DOF_MAX`` row-major
                         (inerters couple body and wheel accelerations, Eltaeb and Esmaio)
``P_CORNER + i*CB + C_*`` corner ``i`` (corner order fl, fr, rl, rr / f, r)
======================== ==============================================================

Every spring and damper is stored as one continuous piecewise-linear law
(``elements.pwl_base`` and ``elements.pwl_term``): base slope ``k0`` and up to
:data:`NBP` breakpoints ``q_j`` with slope changes ``dk_j`` and offsets
``r_j = max(-q_j, 0)``. A linear law has no breakpoint, Verros' dual-rate damper one
(at 0 m/s), the trilinear spring one per stop, and a table ``n - 2``. Springs are
stored relative to static equilibrium (force 0 at travel 0), so the kernels never see
gravity.

The optimiser should change designs through the :class:`Vehicle` (``dataclasses.replace``)
and repack: derived columns (static forces, breakpoints, inverse mass matrix)
depend on several inputs.
"""

from __future__ import annotations

import numpy as np

from suspension_sim.linear.models import mass_matrix_of
from suspension_sim.model.vehicle import (
    DualRateDamper,
    LinearDamper,
    LinearSpring,
    PiecewiseSpring,
    TableDamper,
    TableSpring,
    Vehicle,
)

#: Maximum number of breakpoints of one piecewise-linear law (a table of 34 points).
NBP = 32
N_DOF_MAX = 7

P_NB = 0
P_NC = 1
P_MASS = 2
P_IYY = 3
P_IXX = 4
P_WHEELBASE = 5
P_SKYHOOK = 6
P_MINV = 8
P_CORNER = P_MINV + N_DOF_MAX * N_DOF_MAX  # 57

# corner block
C_X = 0  # longitudinal position, m (front +)
C_Y = 1  # lateral position, m (left +)
C_MU = 2  # unsprung mass, kg
C_KT = 3  # tyre stiffness, N/m
C_CT = 4  # contact damping of eq. 4: tyre damper plus ground-hook damper, N s/m
C_TFLOOR = 5  # lower bound of the contact force: 0 with lift-off, -1e300 without
C_FS = 6  # static spring force, N
C_FT = 7  # static tyre force, N
C_B = 8  # inerter, kg
C_CMIN = 9  # semi-active coefficient range, N s/m
C_CMAX = 10
C_TRAVEL_LIMIT = 11  # m
C_DELAY = 12  # distance behind the front axle, m
C_TRACK = 13  # road track 0 (left) / 1 (right)
C_SN = 14  # number of spring breakpoints
C_SK0 = 15  # spring slope left of all breakpoints (force vs compression), N/m
C_DN = 16  # number of damper breakpoints
C_DC0 = 17  # damper slope left of all breakpoints, N s/m
C_SQ = 18  # spring breakpoints (compression from static), m
C_SDK = C_SQ + NBP  # slope changes
C_SR = C_SDK + NBP  # offsets max(-q, 0)
C_DV = C_SR + NBP  # damper breakpoints (travel rate), m/s
C_DDC = C_DV + NBP
C_DR = C_DDC + NBP
C_LAG = C_DR + NBP  # damper actuator time constant, s (0: none)
C_FMAX = C_LAG + 1  # damper force limit, N (inf: none)
C_CSKY = C_FMAX + 1  # sky-hook damper to the inertial frame, N s/m (Verros et al. 2005, Fig. 1c)
C_CG = C_CSKY + 1  # ground-hook damper beside the tyre, N s/m (Fig. 1c, eq. 4)
CB = C_CG + 1  # corner block length

N_PARAMS = P_CORNER + 4 * CB

#: Column names of a corner block, for documentation and ``param_index``.
CORNER_FIELDS = {
    "x_m": C_X,
    "y_m": C_Y,
    "unsprung_mass_kg": C_MU,
    "tyre_k_npm": C_KT,
    "contact_c_nspm": C_CT,
    "tyre_floor_n": C_TFLOOR,
    "static_spring_force_n": C_FS,
    "static_tyre_force_n": C_FT,
    "inerter_kg": C_B,
    "c_min_nspm": C_CMIN,
    "c_max_nspm": C_CMAX,
    "travel_limit_m": C_TRAVEL_LIMIT,
    "delay_m": C_DELAY,
    "track": C_TRACK,
    "damper_lag_s": C_LAG,
    "damper_force_limit_n": C_FMAX,
    "skyhook_c_nspm": C_CSKY,
    "groundhook_c_nspm": C_CG,
}


def param_index(vehicle: Vehicle, corner: str, field: str) -> int:
    """Column of ``field`` (a key of :data:`CORNER_FIELDS`) of ``corner`` in a packed row."""
    i = vehicle.corner_names.index(corner)
    return P_CORNER + i * CB + CORNER_FIELDS[field]


def _pwl_from_points(x: np.ndarray, f: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Base slope, breakpoints and slope changes of the PWL through points (x, f)."""
    slopes = np.diff(f) / np.diff(x)
    return float(slopes[0]), x[1:-1].copy(), np.diff(slopes)


def spring_pwl(spring, static_deflection_m: float, static_force_n: float):
    """Spring law as (k0, q, dk): force pushing body up vs compression ``q`` from static."""
    if isinstance(spring, LinearSpring):
        return spring.k_npm, np.zeros(0), np.zeros(0)
    if isinstance(spring, PiecewiseSpring):
        k = spring.k_npm
        q, dk = [], []
        k0 = k
        if np.isfinite(spring.rebound_clearance_m):
            k0 = spring.rebound_k_npm
            q.append(-spring.rebound_clearance_m)
            dk.append(k - spring.rebound_k_npm)
        if np.isfinite(spring.bump_clearance_m):
            q.append(spring.bump_clearance_m)
            dk.append(spring.bump_k_npm - k)
        return k0, np.array(q), np.array(dk)
    if isinstance(spring, TableSpring):
        d = np.asarray(spring.deflection_m, dtype=float)
        f = np.asarray(spring.force_n, dtype=float)
        if spring.origin == "free":
            d = d - static_deflection_m
        k0, q, dk = _pwl_from_points(d, f)
        return k0, q, dk
    raise TypeError(spring)


def damper_pwl(damper):
    """Damper law as (c0, v, dc): force opposing the travel rate ``v`` (positive in extension)."""
    if isinstance(damper, LinearDamper):
        return damper.c_nspm, np.zeros(0), np.zeros(0)
    if isinstance(damper, DualRateDamper):
        return damper.c_comp_nspm, np.zeros(1), np.array([damper.c_ext_nspm - damper.c_comp_nspm])
    if isinstance(damper, TableDamper):
        v = np.asarray(damper.velocity_mps, dtype=float)
        f = np.asarray(damper.force_n, dtype=float)
        return _pwl_from_points(v, f)
    raise TypeError(damper)


def _mass_inputs(vehicle: Vehicle, pos: np.ndarray):
    """Body rows ``T``, body inertias, unsprung masses and inerters of :func:`mass_matrix`."""
    nb = vehicle.n_body_dof
    T = np.array([[1.0, -float(pos[i, 0]), float(pos[i, 1])][:nb] for i in range(len(pos))])
    b = vehicle.body
    inertia = [b.mass_kg, b.pitch_inertia_kgm2, b.roll_inertia_kgm2][:nb]
    mu = [c.unsprung_mass_kg for c in vehicle.corners]
    inerter = [c.inerter_kg for c in vehicle.corners]
    return T, inertia, mu, inerter


def mass_matrix(vehicle: Vehicle) -> np.ndarray:
    """Mass matrix of the generalized coordinates ``[heave, (pitch, (roll)), z_wheel...]``.

    From the one builder of the mass, damping and stiffness matrices
    (:func:`suspension_sim.linear.models.second_order_matrices`, its mass part
    :func:`~suspension_sim.linear.models.mass_matrix_of`; inerters ``b_i`` add
    ``b_i E_i^T E_i``, Eltaeb and Esmaio, eqs. 1-2).
    """
    return mass_matrix_of(*_mass_inputs(vehicle, vehicle.corner_positions_m()))


def _inverse_mass_matrix(vehicle: Vehicle, pos: np.ndarray) -> np.ndarray:
    """``inv(mass_matrix(vehicle))``; without inerters the matrix is diagonal and its
    inverse ``1 / m`` (the same numbers as ``np.linalg.inv``, without its overhead)."""
    T, inertia, mu, inerter = _mass_inputs(vehicle, pos)
    if not any(inerter):
        return np.diag(1.0 / np.array(inertia + mu))
    return np.linalg.inv(mass_matrix_of(T, inertia, mu, inerter))


def pack_vehicle(vehicle: Vehicle) -> np.ndarray:
    """Pack ``vehicle`` into a row of length :data:`N_PARAMS` (layout in the module docstring).

    Raises
    ------
    ValueError
        If a table has more than ``NBP + 2`` points.
    """
    p = np.zeros(N_PARAMS)
    nb, nc = vehicle.n_body_dof, vehicle.n_corners
    p[P_NB], p[P_NC] = nb, nc
    b = vehicle.body
    p[P_MASS], p[P_IYY], p[P_IXX] = b.mass_kg, b.pitch_inertia_kgm2, b.roll_inertia_kgm2
    p[P_WHEELBASE] = b.wheelbase_m
    p[P_SKYHOOK] = 1.0 if any(c.skyhook_c_nspm != 0.0 for c in vehicle.corners) else 0.0
    n = nb + nc
    pos = vehicle.corner_positions_m()
    full = np.zeros((N_DOF_MAX, N_DOF_MAX))
    full[:n, :n] = _inverse_mass_matrix(vehicle, pos)
    p[P_MINV : P_MINV + N_DOF_MAX * N_DOF_MAX] = full.ravel()
    st = vehicle.static
    delays = vehicle.axle_delays_m()
    tracks = vehicle.corner_tracks()
    for i, c in enumerate(vehicle.corners):
        o = P_CORNER + i * CB
        p[o + C_X], p[o + C_Y] = pos[i]
        p[o + C_MU] = c.unsprung_mass_kg
        p[o + C_KT] = c.tyre.k_npm
        # the ground hook sits beside the tyre damper (Verros et al. 2005, eq. 4: c1 + cg)
        p[o + C_CT] = c.tyre.c_nspm + c.groundhook_c_nspm
        p[o + C_TFLOOR] = 0.0 if c.tyre.lift_off else -1e300
        p[o + C_FS], p[o + C_FT] = st.spring_force_n[i], st.tyre_force_n[i]
        p[o + C_B] = c.inerter_kg
        p[o + C_CMIN], p[o + C_CMAX] = c.c_min_nspm, c.c_max_nspm
        p[o + C_TRAVEL_LIMIT] = c.travel_limit_m
        p[o + C_LAG], p[o + C_FMAX] = c.damper_lag_s, c.damper_force_limit_n
        p[o + C_CSKY], p[o + C_CG] = c.skyhook_c_nspm, c.groundhook_c_nspm
        p[o + C_DELAY] = delays[i]
        p[o + C_TRACK] = tracks[i]
        k0, q, dk = spring_pwl(c.spring, st.spring_deflection_m[i], st.spring_force_n[i])
        c0, v, dc = damper_pwl(c.damper)
        for what, arr in (("spring", q), ("damper", v)):
            if arr.size > NBP:
                raise ValueError(
                    f"vehicle 'corners.{c.name}.{what}': a table of {arr.size + 2} points is not "
                    f"allowed (at most {NBP + 2} points)"
                )
        p[o + C_SN], p[o + C_SK0] = q.size, k0
        p[o + C_SQ : o + C_SQ + q.size] = q
        p[o + C_SDK : o + C_SDK + q.size] = dk
        p[o + C_SR : o + C_SR + q.size] = np.maximum(-q, 0.0)
        p[o + C_DN], p[o + C_DC0] = v.size, c0
        p[o + C_DV : o + C_DV + v.size] = v
        p[o + C_DDC : o + C_DDC + v.size] = dc
        p[o + C_DR : o + C_DR + v.size] = np.maximum(-v, 0.0)
    return p


def pack_vehicles(vehicles) -> np.ndarray:
    """Pack a population of designs of the same model into shape (n_designs, N_PARAMS)."""
    rows = [pack_vehicle(v) for v in vehicles]
    if not rows:
        raise ValueError("designs: an empty list is not allowed (give at least one vehicle)")
    P = np.vstack(rows)
    if np.unique(P[:, P_NC]).size != 1:
        raise ValueError("designs: mixed models are not allowed (all quarter, half or full cars)")
    return P
