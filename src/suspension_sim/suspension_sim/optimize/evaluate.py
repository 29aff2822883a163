"""Population evaluation: batch kernel over common random roads, or the exact stationary path.

:class:`PopulationEvaluator` turns a population ``X`` (n_designs, n_var) into the
metrics of :data:`~suspension_sim.optimize.problem.METRICS`, one value per design:

* ``time``: every design is packed (:func:`kernel_params.pack_vehicles`) and the whole
  population runs over every road sample in one :func:`kernel_batch.batch_simulate`
  call. The road samples are drawn once from the problem's seed (common random
  numbers: every design sees the same roads, so differences between designs are not
  Monte Carlo noise). Mean squares are averaged over all runs (classes x speeds x
  samples, and bags) before the root is taken; maxima are taken over runs and corners.
* ``stationary``: linear passive quarter cars get the exact stationary variances by
  frequency-domain integration of the batched state space
  (:func:`linear.quarter_car_state_space_batch`, :func:`linear_stationary.stationary_variance`,
  Verros et al. 2005 eq. 8) averaged over the classes and speeds; no road samples.

Results of one design do not depend on which other designs share its batch (kernel
lanes are independent, the frequency grid is fixed by ``n_freq``), so splitting a
population over workers gives bit-identical results.
"""

from __future__ import annotations

import numpy as np

from suspension_sim.metrics.vehicle_metrics import (
    dlc_from_rms,
    performance_index,
    performance_index_terms_from_mean_squares,
    pooled_rms,
)
from suspension_sim.optimize.problem import (
    OptimizationProblem,
    design_vehicle,
    get_path,
)

#: Value given to the metrics of a design whose run diverged, or that the vehicle model or
#: the control law refuses (pymoo cannot rank NaN).
DIVERGED_VALUE = 1e10


class RoadSet:
    """Road inputs of every run, shape (n_roads, N, 3, nc), and what each road is.

    Attributes
    ----------
    groups : list of (road_z, road_v, dt_s, k_start)
        One batch per group (all ISO cases share one group; each bag is its own).
    labels : list of str
        ``"C@20m/s#3"`` or the bag path, one per run, in group order.
    iso_cases : list of dict
        One per ISO run, in the order of the first group: ``label``, ``letter``,
        ``speed_mps``, ``heights_m`` (the profile, shape (n,)), ``dx_m``, ``n_steps``,
        ``dt_s``, ``k_start``: what :mod:`~suspension_sim.optimize.verify` replays
        through the rig.
    """

    def __init__(self, problem: OptimizationProblem, vehicle):
        from road_publisher.iso8608 import WAVELENGTH_MAX_M, class_profiles

        from suspension_sim.model.simulate import road_inputs_from_heights

        self.groups = []
        self.labels = []
        self.speeds = []  # per group: speed of each road, m/s
        self.iso_cases = []
        delays, tracks = vehicle.axle_delays_m(), vehicle.corner_tracks()
        rc = problem.roads
        if rc is not None:
            n_steps = int(round(rc.duration_s / rc.dt_s))
            k_start = int(round(rc.transient_s / rc.dt_s))
            zs, vs = [], []
            for ci, letter in enumerate(rc.classes):
                length = max(rc.speeds_mps) * (n_steps + 2) * rc.dt_s + float(delays.max()) + 1.0
                length = max(length, 1.1 * WAVELENGTH_MAX_M)  # the generator's longest wave
                _, z = class_profiles(letter, rc.samples, length, rc.dx_m, seed=rc.seed + 7919 * ci)
                for speed in rc.speeds_mps:
                    for j in range(rc.samples):
                        rz, rv = road_inputs_from_heights(
                            z[j][None, :], rc.dx_m, delays, tracks, speed, rc.dt_s, n_steps
                        )
                        zs.append(rz)
                        vs.append(rv)
                        self.labels.append(f"{letter}@{speed:g}m/s#{j}")
                        self.iso_cases.append(
                            {
                                "label": self.labels[-1],
                                "letter": letter,
                                "speed_mps": float(speed),
                                "heights_m": z[j],
                                "dx_m": rc.dx_m,
                                "n_steps": n_steps,
                                "dt_s": rc.dt_s,
                                "k_start": k_start,
                            }
                        )
            self.groups.append((np.stack(zs), np.stack(vs), rc.dt_s, k_start))
            self.speeds.append(
                [s for _ in rc.classes for s in rc.speeds_mps for _ in range(rc.samples)]
            )
        dt = rc.dt_s if rc is not None else 0.001
        for bc in problem.bags:
            from suspension_sim.bag.reader import read_bag

            road = read_bag(bc.path).road
            heights = np.nan_to_num(road.left_m[None, :])
            if road.right_m is not None and vehicle.model == "full":
                heights = np.vstack([heights, np.nan_to_num(road.right_m)])
            length = road.left_m.size * road.dx_m - float(delays.max()) - road.dx_m
            duration = bc.duration_s or length / bc.speed_mps
            duration = min(duration, length / bc.speed_mps)
            n_steps = int(duration / dt) - 1
            rz, rv = road_inputs_from_heights(
                heights,
                road.dx_m,
                delays,
                tracks,
                bc.speed_mps,
                dt,
                n_steps,
                start_index=road.start_index,
            )
            k_start = min(int(round(1.0 / dt)), n_steps // 4)
            self.groups.append((rz[None], rv[None], dt, k_start))
            self.speeds.append([bc.speed_mps])
            self.labels.append(bc.path)

    @property
    def n_runs(self) -> int:
        return len(self.labels)


def _quarter_arrays(problem: OptimizationProblem, X: np.ndarray) -> dict[str, np.ndarray]:
    """Linear quarter-car parameters of every design (for the stationary and modal paths)."""
    keys = {
        "ms": "body.mass_kg",
        "mu": "corners.corner.unsprung_mass_kg",
        "k": "corners.corner.spring.k_npm",
        "c": "corners.corner.damper.c_nspm",
        "kt": "corners.corner.tyre.k_npm",
        "ct": "corners.corner.tyre.c_nspm",
        "b": "corners.corner.inerter_kg",
        "csky": "corners.corner.skyhook_c_nspm",
        "cg": "corners.corner.groundhook_c_nspm",
    }
    base = problem.vehicle_data
    out = {}
    for name, path in keys.items():
        try:
            v0 = float(get_path(base, path))
        except KeyError:
            v0 = 0.0
        out[name] = np.full(X.shape[0], v0)
    by_target = {t: i for i, v in enumerate(problem.variables) for t in v.targets}
    for name, path in keys.items():
        if path in by_target:
            out[name] = X[:, by_target[path]].astype(float).copy()
    return out


def quarter_natural_frequencies_hz(ms, mu, k, kt, b=0.0):
    """Undamped natural frequencies (body, wheel) of quarter cars with inerter, Hz.

    Roots of ``det(K - w^2 M) = 0`` with ``M = [[ms + b, -b], [-b, mu + b]]`` and
    ``K = [[k, -k], [-k, k + kt]]`` (Eltaeb and Esmaio, eqs. 1-2 without damping); arrays broadcast.
    """
    ms, mu, k, kt, b = np.broadcast_arrays(
        *(np.asarray(a, dtype=float) for a in (ms, mu, k, kt, b))
    )
    a2 = (ms + b) * (mu + b) - b * b
    a1 = (ms + b) * (k + kt) + (mu + b) * k - 2.0 * b * k
    a0 = k * kt
    disc = np.sqrt(np.maximum(a1 * a1 - 4.0 * a2 * a0, 0.0))
    lam_lo = 2.0 * a0 / (a1 + disc)
    lam_hi = (a1 + disc) / (2.0 * a2)
    return np.sqrt(lam_lo) / (2 * np.pi), np.sqrt(lam_hi) / (2 * np.pi)


class PopulationEvaluator:
    """Metrics of a population of designs of one problem (see the module docstring).

    Parameters
    ----------
    problem : OptimizationProblem
    """

    def __init__(self, problem: OptimizationProblem):
        self.problem = problem
        self.base = design_vehicle(problem, problem.nominal)
        self.needed = set(problem.metrics_needed)
        self.roads = RoadSet(problem, self.base) if problem.evaluation == "time" else None
        lc = self.base.linear_corners(linearise=True)[0] if self.base.model == "quarter" else None
        self._k2_index = None
        if lc is not None:
            for i, v in enumerate(problem.variables):
                if "corners.corner.spring.k_npm" in v.targets:
                    self._k2_index = i

    # -- public -----------------------------------------------------------------------
    def metrics(self, X, *, runs: bool = False) -> dict[str, np.ndarray]:
        """Metrics of every design, arrays of shape (n_designs,).

        With ``runs`` also ``'<metric>@runs'`` arrays (n_designs, n_runs) of the per-run
        values of RMS metrics (time evaluation), for Monte Carlo error estimates.
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if self.problem.evaluation == "stationary":
            out = self._stationary(X)
        else:
            out = self._time(X, runs)
        self._linear(X, out)
        return out

    def _linear_only(self, X) -> dict[str, np.ndarray]:
        """The linear-model metrics alone (natural frequencies, damper force), no simulation."""
        out: dict[str, np.ndarray] = {}
        self._linear(np.atleast_2d(np.asarray(X, dtype=float)), out)
        return out

    # -- paths ------------------------------------------------------------------------
    def _linear(self, X, out) -> None:
        need = self.needed & {"f_body_hz", "f_wheel_hz", "damper_force_rms_n"}
        if not need:
            return
        if self.base.model == "quarter":
            q = _quarter_arrays(self.problem, X)
            fb, fw = quarter_natural_frequencies_hz(q["ms"], q["mu"], q["k"], q["kt"], q["b"])
            out["f_body_hz"], out["f_wheel_hz"] = fb, fw
            if "damper_force_rms_n" in need and "damper_force_rms_n" not in out:
                out["damper_force_rms_n"] = self._damper_force_rms_lyapunov(q)
            return
        from suspension_sim.linear import linear_model
        from suspension_sim.linear.response import undamped_natural_frequencies_hz

        nc = self.base.n_corners
        fb, fw = np.empty(X.shape[0]), np.empty(X.shape[0])
        for i, x in enumerate(X):
            f = np.sort(
                undamped_natural_frequencies_hz(
                    linear_model(design_vehicle(self.problem, x), linearise=True)
                )
            )
            fb[i], fw[i] = f[0], f[-nc]
        out["f_body_hz"], out["f_wheel_hz"] = fb, fw

    def _damper_force_rms_lyapunov(self, q) -> np.ndarray:
        """RMS force ``c * RMS(ds/dt)`` of the linear damper by the Lyapunov equation.

        Side metric of the time evaluation: the linear quarter car (no lift-off) on the
        ISO classes and speeds of the problem, w = 2 over the unbounded band
        (:func:`linear_stationary.stationary_variance_lyapunov`), mean square averaged
        over the cases. Bags are not included.
        """
        from road_publisher.iso8608 import road_class

        from suspension_sim.linear.models import quarter_car_state_space_batch
        from suspension_sim.linear.stationary import stationary_variance_lyapunov

        ss = quarter_car_state_space_batch(
            q["ms"], q["mu"], q["k"], q["c"], q["kt"], q["ct"], q["b"], q["csky"], q["cg"]
        ).select_outputs(["travel_rate"])
        rc = self.problem.roads
        if rc is None:
            raise ValueError(
                "problem 'constraints': damper_force_rms_n needs excitation.roads "
                "(the linear model is driven by the ISO classes)"
            )
        var = np.zeros(q["c"].shape)
        for letter in rc.classes:
            for speed in rc.speeds_mps:
                gd = road_class(letter).gd_n0_mean_m3
                var += stationary_variance_lyapunov(ss, gd, speed)[:, 0]
        return q["c"] * np.sqrt(var / (len(rc.classes) * len(rc.speeds_mps)))

    def _stationary(self, X) -> dict[str, np.ndarray]:
        from road_publisher.iso8608 import road_class

        from suspension_sim.linear.models import quarter_car_state_space_batch
        from suspension_sim.linear.stationary import stationary_variance

        p = self.problem
        q = _quarter_arrays(p, X)
        ss = quarter_car_state_space_batch(
            q["ms"], q["mu"], q["k"], q["c"], q["kt"], q["ct"], q["b"], q["csky"], q["cg"]
        )
        ss = ss.select_outputs(["body_acc", "travel", "tyre_force", "travel_rate"])
        var = np.zeros((X.shape[0], 4))
        n = 0
        for letter in p.roads.classes:
            gd = road_class(letter).gd_n0_mean_m3
            for speed in p.roads.speeds_mps:
                var += stationary_variance(ss, gd, 2.0, speed, n_freq=p.n_freq)
                n += 1
        var /= n
        g = self.base.gravity_mps2
        out = {"damper_force_rms_n": q["c"] * np.sqrt(var[:, 3])}
        static_tyre = (q["ms"] + q["mu"]) * g
        out["body_acc_rms_mps2"] = np.sqrt(var[:, 0])
        out["travel_rms_m"] = np.sqrt(var[:, 1])
        out["dyn_tyre_force_rms_n"] = np.sqrt(var[:, 2])
        out["dlc"] = dlc_from_rms(out["dyn_tyre_force_rms_n"], static_tyre)
        self._index(out, var[:, 0], var[:, 1], var[:, 2], q["ms"], q["k"])
        return out

    def _index(self, out, acc2, travel2, tyre2, ms, k2) -> None:
        """Verros et al. 2005 eq. 8 from mean squares (normalised by (m2 g)^2)."""
        terms = performance_index_terms_from_mean_squares(
            acc2, k2**2 * travel2, tyre2, ms, self.base.gravity_mps2
        )
        out.update(terms)
        out["J"] = performance_index(
            terms["J1"], terms["J2"], terms["J3"], self.problem.index_weights
        )

    def _time(self, X, runs: bool) -> dict[str, np.ndarray]:
        from suspension_sim.model.kernel_batch import batch_simulate
        from suspension_sim.model.kernel_params import pack_vehicles

        vehicles, invalid = [], np.zeros(X.shape[0], dtype=bool)
        for i, x in enumerate(X):
            try:
                vehicles.append(design_vehicle(self.problem, x))
            except ValueError:  # a combination the vehicle model refuses: infeasible design
                vehicles.append(self.base)
                invalid[i] = True
        P = pack_vehicles(vehicles)
        need_aw = "aw_mps2" in self.needed
        results = []
        for g, (rz, rv, dt, k0) in enumerate(self.roads.groups):
            if self.problem.controller is not None:
                res = closed_loop_batch(
                    self.problem, X, vehicles, rz, rv, dt, k0, self.roads.speeds[g], need_aw
                )
            else:
                res = batch_simulate(P, rz, rv, dt, k_start=k0, record_az=need_aw, on_diverge="nan")
            results.append(res)
        return self.aggregate(results, vehicles, invalid, runs)

    def aggregate(self, results, vehicles, invalid=None, runs: bool = False):
        """Metrics of designs from their per-run statistics (one :class:`BatchResult` per group).

        The one place where runs become metrics: the batch kernel's results, the closed-loop
        runs and the rig's bags (:mod:`~suspension_sim.optimize.verify`) all pass through it.
        Mean squares are averaged over the runs before the root; maxima are over runs and
        corners. ``runs`` adds ``'<metric>@runs'`` arrays (n_designs, n_runs) of per-run values.
        """
        need_aw = "aw_mps2" in self.needed
        if invalid is None:
            invalid = np.zeros(len(vehicles), dtype=bool)
        parts = []
        for g, res in enumerate(results):
            aw2 = None
            if need_aw:
                aw2 = _weighted_mean_square(res.az, 1.0 / self.roads.groups[g][2])
            parts.append((res, aw2))
        ms_runs = [r.mean_squares() for r, _ in parts]
        cat = {
            "acc2": np.hstack([m["heave_acc"] for m in ms_runs]),
            "pitch2": np.hstack([m["pitch_acc"] for m in ms_runs]),
            "roll2": np.hstack([m["roll_acc"] for m in ms_runs]),
            "travel2": np.concatenate([m["travel"] for m in ms_runs], axis=1),
            "travel_max": np.concatenate([r.max_abs_travel_m for r, _ in parts], axis=1),
            "damper_max": np.concatenate([r.max_abs_damper_force_n for r, _ in parts], axis=1),
            "tyre2": np.concatenate([m["dyn_tyre_force"] for m in ms_runs], axis=1),
            "hop": np.concatenate([r.wheel_hop_share for r, _ in parts], axis=1),
        }
        ft = parts[0][0].static_tyre_force_n  # (nd, nc)
        tyre_rms_c = pooled_rms(cat["tyre2"], axis=1)  # (nd, nc)
        travel_rms_c = pooled_rms(cat["travel2"], axis=1)
        out = {
            "body_acc_rms_mps2": pooled_rms(cat["acc2"], axis=1),
            "pitch_acc_rms_radps2": pooled_rms(cat["pitch2"], axis=1),
            "roll_acc_rms_radps2": pooled_rms(cat["roll2"], axis=1),
            "travel_rms_m": travel_rms_c.max(axis=1),
            "travel_max_m": cat["travel_max"].max(axis=(1, 2)),
            "damper_force_max_n": cat["damper_max"].max(axis=(1, 2)),
            "dyn_tyre_force_rms_n": tyre_rms_c.max(axis=1),
            "dlc": dlc_from_rms(tyre_rms_c, ft).max(axis=1),
            "wheel_hop_share": cat["hop"].mean(axis=1).max(axis=1),
        }
        if need_aw:
            out["aw_mps2"] = pooled_rms(np.hstack([a for _, a in parts]), axis=1)
        if self.base.n_corners > 1:  # per-corner values (reported, not selectable)
            dlc_c = dlc_from_rms(tyre_rms_c, ft)
            for i, name in enumerate(self.base.corner_names):
                out[f"dlc_{name}"] = dlc_c[:, i]
                out[f"travel_rms_m_{name}"] = travel_rms_c[:, i]
        if self.base.model == "quarter":
            k2 = np.array([v.linear_corners(linearise=True)[0].k_npm for v in vehicles])
            ms = np.array([v.body.mass_kg for v in vehicles])
            self._index(
                out,
                cat["acc2"].mean(axis=1),
                cat["travel2"][:, :, 0].mean(axis=1),
                cat["tyre2"][:, :, 0].mean(axis=1),
                ms,
                k2,
            )
            if runs:
                r = {}
                self._index(
                    r,
                    cat["acc2"],
                    cat["travel2"][:, :, 0],
                    cat["tyre2"][:, :, 0],
                    ms[:, None],
                    k2[:, None],
                )
                for key in ("J1", "J2", "J3", "J"):
                    out[key + "@runs"] = r[key]
        if runs:
            out["body_acc_rms_mps2@runs"] = np.sqrt(cat["acc2"])
            out["pitch_acc_rms_radps2@runs"] = np.sqrt(cat["pitch2"])
            out["roll_acc_rms_radps2@runs"] = np.sqrt(cat["roll2"])
            out["travel_rms_m@runs"] = np.sqrt(cat["travel2"]).max(axis=2)
            out["dyn_tyre_force_rms_n@runs"] = np.sqrt(cat["tyre2"]).max(axis=2)
            out["dlc@runs"] = dlc_from_rms(np.sqrt(cat["tyre2"]), ft[:, None, :]).max(axis=2)
            out["travel_max_m@runs"] = cat["travel_max"].max(axis=2)
            out["damper_force_max_n@runs"] = cat["damper_max"].max(axis=2)
            out["wheel_hop_share@runs"] = cat["hop"].max(axis=2)
            if need_aw:
                out["aw_mps2@runs"] = np.sqrt(np.hstack([a for _, a in parts]))
        bad = ~np.isfinite(cat["acc2"]).all(axis=1) | invalid
        for key in list(out):
            if "@" not in key:
                out[key] = np.where(bad, DIVERGED_VALUE, out[key])
        return out


def stats_from_columns(columns, vehicle, k0: int, n: int) -> np.ndarray:
    """Per-run statistics (the batch kernel's ``S_*`` columns) of one recorded run.

    ``columns`` are ``ridelab simulate`` columns (:meth:`SimulationResult.columns`, or
    :attr:`Bag.columns` of a rig bag: the same names); rows ``k0 .. n - 1`` count, as the
    batch kernel's steps ``k_start .. n_steps - 1``. Returns shape (N_STATS,).
    """
    from suspension_sim.model.channels import body_acc_channel
    from suspension_sim.model.kernel_batch import (
        N_CORNER_STATS,
        N_STATS,
        S_CORNER,
        S_HEAVE_ACC2,
        S_PITCH_ACC2,
        S_ROLL_ACC2,
        SC_AIR_STEPS,
        SC_DYN_TYRE2,
        SC_MAX_DAMPER,
        SC_MAX_TRAVEL,
        SC_TRAVEL2,
    )

    c = columns
    st = np.zeros(N_STATS)
    acc = c[body_acc_channel(c)][k0:n]
    st[S_HEAVE_ACC2] = np.sum(acc * acc)
    if "pitch_acc_radps2" in c:
        st[S_PITCH_ACC2] = np.sum(c["pitch_acc_radps2"][k0:n] ** 2)
    if "roll_acc_radps2" in c:
        st[S_ROLL_ACC2] = np.sum(c["roll_acc_radps2"][k0:n] ** 2)
    ft = vehicle.static.tyre_force_n
    for i, s in enumerate(vehicle.corner_suffixes):
        b = S_CORNER + N_CORNER_STATS * i
        tr = c["travel_m" + s][k0:n]
        fdyn = c["tyre_force_n" + s][k0:n] - ft[i]
        st[b + SC_TRAVEL2] = np.sum(tr * tr)
        st[b + SC_MAX_TRAVEL] = np.max(np.abs(tr))
        st[b + SC_DYN_TYRE2] = np.sum(fdyn * fdyn)
        st[b + SC_AIR_STEPS] = np.sum(c["contact" + s][k0:n] < 0.5)
        st[b + SC_MAX_DAMPER] = np.max(np.abs(c["damper_force_n" + s][k0:n]))
    return st


def closed_loop_batch(problem, X, vehicles, rz, rv, dt, k0, speeds, record_az):
    """Closed-loop runs of every design over every road, as a :class:`BatchResult`.

    One :func:`simulate.simulate` call per (design, road) with the design's controller
    (``problem.controller`` with its gain variables, :func:`control.resolve_controller`);
    the same statistics as :func:`kernel_batch.batch_simulate` from step ``k0`` on
    (:func:`stats_from_columns`).
    """
    from suspension_sim.control.defaults import resolve_controller
    from suspension_sim.model.channels import body_acc_channel
    from suspension_sim.model.kernel_batch import N_STATS, BatchResult
    from suspension_sim.model.simulate import simulate
    from suspension_sim.model.stepper import SimulationDiverged
    from suspension_sim.optimize.problem import controller_spec

    nd, nr, n = len(vehicles), rz.shape[0], rz.shape[1]
    stats = np.zeros((nd, nr, N_STATS))
    status = np.full((nd, nr), -1, dtype=np.int64)
    az = np.zeros((nd, nr, n - k0)) if record_az else None
    ft = np.array([v.static.tyre_force_n for v in vehicles])
    for d, (x, v) in enumerate(zip(X, vehicles, strict=True)):
        try:
            ctrl = resolve_controller(controller_spec(problem, x) or "passive", v)
        except ValueError:  # gains the law refuses together (e.g. c22 < c21): infeasible
            stats[d] = np.nan
            status[d] = 0
            continue
        for r in range(nr):
            try:
                res = simulate(
                    v,
                    None,
                    speed_mps=speeds[r],
                    duration_s=n * dt,
                    dt_s=dt,
                    controller=ctrl,
                    road_arrays=(rz[r], rv[r]),
                )
            except SimulationDiverged:
                status[d, r] = 0
                stats[d, r] = np.nan
                continue
            c = res.columns()
            stats[d, r] = stats_from_columns(c, v, k0, n)
            if record_az:
                az[d, r] = c[body_acc_channel(c)][k0:n]
    return BatchResult(stats, status, n - k0, ft, az)


def _weighted_mean_square(az: np.ndarray, fs_hz: float) -> np.ndarray:
    """Mean square of the Wk-weighted heave acceleration per run (ISO 2631-1:1997, 6.4).

    The weighting filter starts from rest at the end of the transient; its first
    second (the 0.4 Hz high pass settling) is dropped from the mean.
    """
    from suspension_sim.metrics.iso2631 import apply_weighting

    nd, nr, n = az.shape
    skip = min(int(fs_hz), n // 3)
    out = np.full((nd, nr), np.nan)
    for d in range(nd):
        for r in range(nr):
            a = az[d, r]
            if np.all(np.isfinite(a)):
                w = apply_weighting(a, fs_hz, "k")[skip:]
                out[d, r] = np.mean(w * w)
    return out


def objectives_and_constraints(problem: OptimizationProblem, m: dict[str, np.ndarray]):
    """pymoo arrays from metrics: ``F`` (n, n_obj), to minimise, and ``G`` (n, n_constr).

    ``G <= 0`` is feasible (pymoo); each bound gives ``(value - upper) / |upper|`` or
    ``(lower - value) / |lower|`` (scaled so that constraints of different units weigh
    alike).
    """
    F = np.column_stack([o.sign * m[o.metric] for o in problem.objectives])
    cols = []
    for c in problem.constraints:
        v = m[c.metric]
        if c.upper is not None:
            cols.append((v - c.upper) / max(abs(c.upper), 1e-300))
        if c.lower is not None:
            cols.append((c.lower - v) / max(abs(c.lower), 1e-300))
    G = np.column_stack(cols) if cols else np.zeros((F.shape[0], 0))
    return F, G


def constraint_margins(problem: OptimizationProblem, m: dict[str, np.ndarray]) -> dict:
    """Margins in the metric's unit, ``> 0`` feasible: ``upper - value``, ``value - lower``."""
    out = {}
    for c in problem.constraints:
        v = m[c.metric]
        if c.upper is not None:
            out[f"{c.metric}<={c.upper:g}"] = c.upper - v
        if c.lower is not None:
            out[f"{c.metric}>={c.lower:g}"] = v - c.lower
    return out


def evaluate_chunk(problem: OptimizationProblem, X: np.ndarray) -> dict[str, np.ndarray]:
    """Metrics of the designs ``X`` (a worker task; the evaluator is cached per process)."""
    return _cached_evaluator(problem).metrics(X)


_CACHE: dict[int, PopulationEvaluator] = {}


def _cached_evaluator(problem: OptimizationProblem) -> PopulationEvaluator:
    import pickle
    import zlib

    key = zlib.crc32(pickle.dumps(problem))
    ev = _CACHE.get(key)
    if ev is None:
        _CACHE.clear()
        ev = _CACHE[key] = PopulationEvaluator(problem)
    return ev


__all__ = [
    "PopulationEvaluator",
    "RoadSet",
    "constraint_margins",
    "evaluate_chunk",
    "objectives_and_constraints",
    "quarter_natural_frequencies_hz",
    "stats_from_columns",
]
