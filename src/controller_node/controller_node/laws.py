"""Semi-active damper control laws, compiled with numba: one source of truth for every run.

The sim node (through the controller node), the offline simulator and the optimiser all call
:func:`compute_command`, so a live run and an offline run with the same measurements produce
bit-identical damper commands.

Conventions (see ``docs/control.md``)
-------------------------------------
* Displacements and velocities are positive up, measured from static equilibrium.
* ``travel = z_body - z_wheel`` (negative in compression); ``travel_rate`` is its rate ``v_rel``.
* Mode 1 (coefficient): the plant applies the damper force on the body ``-c * v_rel`` and on the
  wheel ``+c * v_rel``, with ``c`` clipped to the corner's ``[c_min, c_max]``.
* Mode 2 (force): the plant replaces the damper by an ideal actuator between body and wheel that
  pushes the body with ``out_force`` (positive up) and the wheel with ``-out_force``.
* "Damper tension" ``f`` below is the force a damper of coefficient ``c`` develops, ``f = c v_rel``;
  the force on the body is ``-f``. A semi-active damper can realise a demanded ``f`` only when
  ``f * v_rel > 0`` (it can only dissipate).

The layouts (modes, law ids, measurement columns, memory, gains) are in
:mod:`controller_node.law_layout`; this module re-exports them.
"""

from __future__ import annotations

import math

from numba import njit

# the laws read the layout as globals; ``laws.X`` stays valid for every name of it
from controller_node.law_layout import ADD as ADD
from controller_node.law_layout import BODY_AZ as BODY_AZ
from controller_node.law_layout import BODY_VZ as BODY_VZ
from controller_node.law_layout import BODY_Z as BODY_Z
from controller_node.law_layout import DUAL_C2 as DUAL_C2
from controller_node.law_layout import DUAL_C21 as DUAL_C21
from controller_node.law_layout import DUAL_C22 as DUAL_C22
from controller_node.law_layout import DUAL_CG as DUAL_CG
from controller_node.law_layout import DUAL_CSKY as DUAL_CSKY
from controller_node.law_layout import G_C_MAX as G_C_MAX
from controller_node.law_layout import G_C_MIN as G_C_MIN
from controller_node.law_layout import GROUNDHOOK as GROUNDHOOK
from controller_node.law_layout import HYBRID as HYBRID
from controller_node.law_layout import HYBRID_ALPHA as HYBRID_ALPHA
from controller_node.law_layout import HYBRID_CG as HYBRID_CG
from controller_node.law_layout import HYBRID_CSKY as HYBRID_CSKY
from controller_node.law_layout import IDEAL_C2 as IDEAL_C2
from controller_node.law_layout import IDEAL_CG as IDEAL_CG
from controller_node.law_layout import IDEAL_CSKY as IDEAL_CSKY
from controller_node.law_layout import MEAS_FIELDS as MEAS_FIELDS
from controller_node.law_layout import MODE_COEFFICIENT as MODE_COEFFICIENT
from controller_node.law_layout import MODE_FORCE as MODE_FORCE
from controller_node.law_layout import MODE_PASSIVE as MODE_PASSIVE
from controller_node.law_layout import N_GAINS as N_GAINS
from controller_node.law_layout import N_LAWS as N_LAWS
from controller_node.law_layout import N_MEAS as N_MEAS
from controller_node.law_layout import N_MEMORY as N_MEMORY
from controller_node.law_layout import PASSIVE as PASSIVE
from controller_node.law_layout import PID as PID
from controller_node.law_layout import PID_KD as PID_KD
from controller_node.law_layout import PID_KI as PID_KI
from controller_node.law_layout import PID_KP as PID_KP
from controller_node.law_layout import PID_MEM_DEMAND as PID_MEM_DEMAND
from controller_node.law_layout import PID_MEM_INTEGRAL as PID_MEM_INTEGRAL
from controller_node.law_layout import PID_MEM_SATURATED as PID_MEM_SATURATED
from controller_node.law_layout import PID_SIGNAL as PID_SIGNAL
from controller_node.law_layout import PID_SIGNAL_DISPLACEMENT as PID_SIGNAL_DISPLACEMENT
from controller_node.law_layout import PID_SIGNAL_VELOCITY as PID_SIGNAL_VELOCITY
from controller_node.law_layout import ROAD_VZ as ROAD_VZ
from controller_node.law_layout import ROAD_Z as ROAD_Z
from controller_node.law_layout import SH_ADD as SH_ADD
from controller_node.law_layout import SHADD_ALPHA_RADPS as SHADD_ALPHA_RADPS
from controller_node.law_layout import SKY_CSKY as SKY_CSKY
from controller_node.law_layout import SKYHOOK_CONTINUOUS as SKYHOOK_CONTINUOUS
from controller_node.law_layout import SKYHOOK_DUAL as SKYHOOK_DUAL
from controller_node.law_layout import SKYHOOK_IDEAL as SKYHOOK_IDEAL
from controller_node.law_layout import SKYHOOK_ONOFF as SKYHOOK_ONOFF
from controller_node.law_layout import TRAVEL as TRAVEL
from controller_node.law_layout import TRAVEL_RATE as TRAVEL_RATE
from controller_node.law_layout import WHEEL_VZ as WHEEL_VZ
from controller_node.law_layout import WHEEL_Z as WHEEL_Z


@njit(cache=True)
def coefficient_for_tension(f_n, v_rel_mps, c_min, c_max):
    """Damper coefficient that best realises a demanded damper tension (clipped control).

    Parameters
    ----------
    f_n : float
        Demanded damper tension ``f`` in N (force on the body ``-f``, on the wheel ``+f``).
    v_rel_mps : float
        Suspension travel rate ``v_rel = v_body - v_wheel`` in m/s.
    c_min, c_max : float
        Range of the coefficient in N s/m, ``0 <= c_min <= c_max``.

    Returns
    -------
    float
        ``clip(f / v_rel, c_min, c_max)`` when ``f * v_rel > 0``; ``c_min`` otherwise (the demand
        would need energy, which a semi-active damper cannot give). This is the saturation of
        Verros et al. 2005, eq. 3, written without a division by ``v_rel``, so ``v_rel = 0`` and
        NaN measurements give ``c_min``.
    """
    p = f_n * v_rel_mps
    if not p > 0.0:
        return c_min
    v2 = v_rel_mps * v_rel_mps
    if p >= c_max * v2:
        return c_max
    c = p / v2
    if c < c_min:
        return c_min
    return c


@njit(cache=True)
def ideal_tension(csky, c2, cg, meas, i):
    """``Fc = csky v_body + c2 (v_body - v_wheel) - cg (v_wheel - v_road)`` of corner ``i``
    (Verros et al. 2005, Fig. 1(c); :func:`skyhook_ideal_force`)."""
    return (
        csky * meas[i, BODY_VZ]
        + c2 * meas[i, TRAVEL_RATE]
        - cg * (meas[i, WHEEL_VZ] - meas[i, ROAD_VZ])
    )


@njit(cache=True)
def skyhook_ideal_force(gains, meas, out_force):
    """Ideal sky-hook and ground-hook reference as an active force (mode 2).

    Verros, Natsiavas and Papadimitriou 2005, Fig. 1(c) and the control force of Section 2::

        Fc = csky v_body + c2 (v_body - v_wheel) - cg (v_wheel - v_road)
        F_body = -Fc                      (force on the body, positive up)

    ``Fc`` is a tension between the two masses: the body receives ``-Fc`` (sky-hook and passive
    damping opposing body velocity) and the wheel ``+Fc``, so the wheel feels ``-cg (v_wheel -
    v_road)``, the ground-hook damper that the paper's eq. 4 puts in parallel with the tyre.
    The signs are lost in the seed's text; they follow from that physical reading.
    """
    csky = gains[IDEAL_CSKY]
    c2 = gains[IDEAL_C2]
    cg = gains[IDEAL_CG]
    for i in range(meas.shape[0]):
        out_force[i] = -ideal_tension(csky, c2, cg, meas, i)


@njit(cache=True)
def skyhook_dual_coefficient(gains, meas, out_coef):
    """Semi-active dual-switch sky-hook (Verros et al. 2005, eq. 3).

    The coefficient that would reproduce the ideal control force, ``c2 = Fc / (v_body -
    v_wheel)`` with ``Fc`` of :func:`skyhook_ideal_force`, saturated to ``[c21, c22]``:
    ``c21`` when ``c2 <= c21`` (including every non-dissipative demand), ``c22`` when
    ``c2 >= c22``.
    """
    csky = gains[DUAL_CSKY]
    c2 = gains[DUAL_C2]
    cg = gains[DUAL_CG]
    for i in range(meas.shape[0]):
        fc = ideal_tension(csky, c2, cg, meas, i)
        out_coef[i] = coefficient_for_tension(
            fc, meas[i, TRAVEL_RATE], gains[DUAL_C21], gains[DUAL_C22]
        )


@njit(cache=True)
def two_state_coefficient(gains, meas, col, opposed, out_coef):
    """Two-state laws: ``c_max`` where ``meas[:, col] * v_rel > 0`` (``< 0`` if ``opposed``),
    else ``c_min``.

    - on-off sky-hook (Karnopp, Crosby and Harwood 1974), ``col = BODY_VZ``: the damper force
      ``-c v_rel`` on the body then opposes the body velocity;
    - ground-hook (Sammier, Sename and Dugard 2003), ``col = WHEEL_VZ``, ``opposed``: the
      damper force ``+c v_rel`` on the wheel then opposes the wheel velocity (the continuous
      ground-hook is ``hybrid`` with ``alpha = 0``);
    - ADD, the acceleration-driven damper (Savaresi and Spelta 2007, after Savaresi et al.
      2005), ``col = BODY_AZ``: the damper force on the body then opposes the body
      acceleration.
    """
    c_min = gains[G_C_MIN]
    c_max = gains[G_C_MAX]
    for i in range(meas.shape[0]):
        p = meas[i, col] * meas[i, TRAVEL_RATE]
        on = p < 0.0 if opposed else p > 0.0
        out_coef[i] = c_max if on else c_min


@njit(cache=True)
def skyhook_continuous_coefficient(gains, meas, out_coef):
    """Continuous (clipped) sky-hook, Karnopp, Crosby and Harwood 1974.

    Demanded tension ``f = csky v_body`` (sky-hook force ``-csky v_body`` on the body), realised
    by ``c = clip(csky v_body / v_rel, c_min, c_max)`` when ``v_body v_rel > 0``, else ``c_min``.
    """
    c_min = gains[G_C_MIN]
    c_max = gains[G_C_MAX]
    csky = gains[SKY_CSKY]
    for i in range(meas.shape[0]):
        f = csky * meas[i, BODY_VZ]
        out_coef[i] = coefficient_for_tension(f, meas[i, TRAVEL_RATE], c_min, c_max)


@njit(cache=True)
def hybrid_coefficient(gains, meas, out_coef):
    """Hybrid sky-hook / ground-hook (Sammier et al. 2003; blend of Goncalves and Ahmadian 2003).

    Demanded tension ``f = alpha csky s_sh + (1 - alpha) cg s_gh`` with
    ``s_sh = v_body`` if ``v_body v_rel > 0`` else 0 and ``s_gh = -v_wheel`` if
    ``-v_wheel v_rel > 0`` else 0, realised by ``clip(f / v_rel, c_min, c_max)`` (``c_min`` when
    ``f = 0``). ``alpha = 1`` is the continuous sky-hook, ``alpha = 0`` the continuous ground-hook.
    """
    c_min = gains[G_C_MIN]
    c_max = gains[G_C_MAX]
    alpha = gains[HYBRID_ALPHA]
    csky = gains[HYBRID_CSKY]
    cg = gains[HYBRID_CG]
    for i in range(meas.shape[0]):
        v_rel = meas[i, TRAVEL_RATE]
        vb = meas[i, BODY_VZ]
        vw = meas[i, WHEEL_VZ]
        f = 0.0
        if vb * v_rel > 0.0:
            f += alpha * csky * vb
        if -vw * v_rel > 0.0:
            f -= (1.0 - alpha) * cg * vw
        out_coef[i] = coefficient_for_tension(f, v_rel, c_min, c_max)


@njit(cache=True)
def sh_add_coefficient(gains, meas, out_coef):
    """Mixed sky-hook / ADD (Savaresi and Spelta 2007).

    Where ``a_body^2 - alpha^2 v_body^2 <= 0`` (motion slower than the cross-over ``alpha``,
    rad/s) the sky-hook rule holds (``c_max`` if ``v_body v_rel > 0``), elsewhere the ADD rule
    (``c_max`` if ``a_body v_rel > 0``); ``c_min`` otherwise.
    """
    c_min = gains[G_C_MIN]
    c_max = gains[G_C_MAX]
    alpha = gains[SHADD_ALPHA_RADPS]
    alpha2 = alpha * alpha
    for i in range(meas.shape[0]):
        vb = meas[i, BODY_VZ]
        ab = meas[i, BODY_AZ]
        slow = ab * ab - alpha2 * vb * vb <= 0.0
        on = (vb if slow else ab) * meas[i, TRAVEL_RATE] > 0.0
        out_coef[i] = c_max if on else c_min


@njit(cache=True)
def pid_coefficient(gains, meas, dt_s, memory, out_coef):
    """PID on body displacement or velocity, set-point 0, mapped into the damper range.

    The quarter-car rig paper (semi-active quarter car with a PID controller, Fig. 13, Tables
    VI-VII). With ``y`` the body displacement (``signal = 0``) or velocity (``signal = 1``) and ``e
    = -y``::

        u = kp e + ki I + kd de/dt       (demanded force on the body, N, positive up)
        de/dt = -dy/dt                   (measured: body velocity, resp. body acceleration)
        I_k = I_{k-1} + e_k dt_s         (backward Euler)

    The damper realises the tension ``-u`` by :func:`coefficient_for_tension`. Anti-windup by
    conditional integration: when the realised force differs from ``u`` (saturation at
    ``c_min``/``c_max`` or a demand the damper cannot dissipate), the step's integration is
    dropped if it would push ``u`` further from what the damper delivers.
    ``memory[:, PID_MEM_INTEGRAL]`` holds ``I``.
    """
    c_min = gains[G_C_MIN]
    c_max = gains[G_C_MAX]
    kp = gains[PID_KP]
    ki = gains[PID_KI]
    kd = gains[PID_KD]
    use_velocity = gains[PID_SIGNAL] >= 0.5
    for i in range(meas.shape[0]):
        if use_velocity:
            y = meas[i, BODY_VZ]
            dy = meas[i, BODY_AZ]
        else:
            y = meas[i, BODY_Z]
            dy = meas[i, BODY_VZ]
        v_rel = meas[i, TRAVEL_RATE]
        e = -y
        integ_old = memory[i, PID_MEM_INTEGRAL]
        step = e * dt_s
        integ = integ_old + step
        if not math.isfinite(integ):
            integ = integ_old
        base = kp * e - kd * dy
        u = base + ki * integ
        c = coefficient_for_tension(-u, v_rel, c_min, c_max)
        excess = u - (-c * v_rel)
        saturated = abs(excess) > 1e-9 * (1.0 + abs(u))
        if saturated and excess * ki * step > 0.0:
            integ = integ_old
            u = base + ki * integ
            c = coefficient_for_tension(-u, v_rel, c_min, c_max)
            excess = u - (-c * v_rel)
            saturated = abs(excess) > 1e-9 * (1.0 + abs(u))
        memory[i, PID_MEM_INTEGRAL] = integ
        memory[i, PID_MEM_DEMAND] = u
        memory[i, PID_MEM_SATURATED] = 1.0 if saturated else 0.0
        out_coef[i] = c


@njit(cache=True)
def _check_command_arrays(law_id, gains, meas, memory, out_coef, out_force):
    n = meas.shape[0]
    if law_id < 0 or law_id >= N_LAWS:
        raise ValueError("compute_command: unknown law_id")
    if gains.shape[0] < N_GAINS[law_id]:
        raise ValueError("compute_command: gains array too short for this law")
    if meas.shape[1] < N_MEAS:
        raise ValueError("compute_command: meas needs N_MEAS columns")
    if memory.shape[0] < n or memory.shape[1] < N_MEMORY:
        raise ValueError("compute_command: memory must have shape (n_corners, N_MEMORY)")
    if out_coef.shape[0] < n or out_force.shape[0] < n:
        raise ValueError("compute_command: out_coef and out_force need n_corners entries")


@njit(cache=True)
def _coefficient_law(law_id, gains, meas, dt_s, memory, out_coef):
    """The coefficient (mode 1) law ``law_id`` into ``out_coef``, before clipping."""
    if law_id == SKYHOOK_ONOFF or law_id == GROUNDHOOK or law_id == ADD:
        col = BODY_VZ if law_id == SKYHOOK_ONOFF else WHEEL_VZ if law_id == GROUNDHOOK else BODY_AZ
        two_state_coefficient(gains, meas, col, law_id == GROUNDHOOK, out_coef)
    elif law_id == SKYHOOK_DUAL:
        skyhook_dual_coefficient(gains, meas, out_coef)
    elif law_id == SKYHOOK_CONTINUOUS:
        skyhook_continuous_coefficient(gains, meas, out_coef)
    elif law_id == HYBRID:
        hybrid_coefficient(gains, meas, out_coef)
    elif law_id == SH_ADD:
        sh_add_coefficient(gains, meas, out_coef)
    else:
        pid_coefficient(gains, meas, dt_s, memory, out_coef)


@njit(cache=True)
def compute_command(law_id, gains, meas, dt_s, memory, out_coef, out_force):
    """Damper command of one control step for every corner.

    Parameters
    ----------
    law_id : int
        One of the law constants (``PASSIVE`` .. ``PID``).
    gains : ndarray, shape (N_GAINS[law_id],)
        The law's gains, layout by the index constants of this module (N s/m, rad/s, ...).
    meas : ndarray, shape (n_corners, N_MEAS)
        Per-corner measurements, columns ``BODY_Z`` .. ``ROAD_VZ`` (SI units).
    dt_s : float
        Control period in s (used by ``PID``; 0 means "do not integrate this step").
    memory : ndarray, shape (n_corners, N_MEMORY)
        The law's own state, zero at start, updated in place.
    out_coef : ndarray, shape (>= n_corners,)
        Commanded coefficient per corner in N s/m (mode 1), written in place; 0 in other modes.
    out_force : ndarray, shape (>= n_corners,)
        Ideal actuator force on the body per corner in N, positive up (mode 2), written in
        place; 0 in other modes.

    Returns
    -------
    int
        ``MODE_PASSIVE``, ``MODE_COEFFICIENT`` or ``MODE_FORCE``.

    Notes
    -----
    In mode 1 every coefficient is finite and inside ``[gains[G_C_MIN], gains[G_C_MAX]]`` (NaN
    measurements give ``c_min``); in mode 2 a non-finite force is replaced by 0.
    """
    n = meas.shape[0]
    _check_command_arrays(law_id, gains, meas, memory, out_coef, out_force)
    for i in range(n):
        out_coef[i] = 0.0
        out_force[i] = 0.0

    if law_id == PASSIVE:
        return MODE_PASSIVE
    if law_id == SKYHOOK_IDEAL:
        skyhook_ideal_force(gains, meas, out_force)
        for i in range(n):
            if not math.isfinite(out_force[i]):
                out_force[i] = 0.0
        return MODE_FORCE

    _coefficient_law(law_id, gains, meas, dt_s, memory, out_coef)
    c_min = gains[G_C_MIN]
    c_max = gains[G_C_MAX]
    for i in range(n):
        c = out_coef[i]
        if not c >= c_min:
            out_coef[i] = c_min
        elif c > c_max:
            out_coef[i] = c_max
    return MODE_COEFFICIENT


@njit(cache=True)
def compute_command_from_block(
    law_id, gains, block, rows, n, dt_s, meas, memory, coef, force, out_coef, out_force
):
    """:func:`compute_command` on measurements read from a ``VehicleState``'s CDR bytes.

    The controller node's path for one state, in one compiled call: gather the
    measurements, run the law, write the command's arrays.

    Parameters
    ----------
    block : ndarray, shape (n_rows * n_max,)
        The state's per-corner ``float64[n_max]`` fields that hold :data:`MEAS_FIELDS`,
        back to back (a view of the received bytes), ``n_max = meas.shape[0]``.
    rows : ndarray of int64, shape (N_MEAS,)
        Row in ``block`` of each :data:`MEAS_FIELDS` column.
    n : int
        Corners of the state (``corner_count``), ``1 <= n <= n_max``.
    meas, memory : ndarray, shapes (n_max, N_MEAS), (n_max, N_MEMORY)
        Measurement scratch and the law's state (its first ``n`` rows are used).
    coef, force : ndarray, shape (n_max,)
        The law's outputs (:func:`compute_command` writes the first ``n``).
    out_coef, out_force : ndarray, shape (n_max,)
        The command's ``coefficient_nspm`` and ``force_n`` (views of its buffer): set to
        ``coef`` and ``force``.

    Returns
    -------
    int
        The command's mode, as :func:`compute_command`.
    """
    n_max = meas.shape[0]
    for col in range(rows.shape[0]):
        base = rows[col] * n_max
        for i in range(n):
            meas[i, col] = block[base + i]
    mode = compute_command(law_id, gains, meas[:n], dt_s, memory[:n], coef, force)
    for i in range(n_max):
        out_coef[i] = coef[i]
        out_force[i] = force[i]
    return mode
