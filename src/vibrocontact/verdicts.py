"""Every claim of the paper that the book checks, computed: one record per claim.

A record is a plain dict::

    {"key": short id, "claim": the paper's statement, "reference": "paper, Fig. 2" etc.,
     "verdict": "reproduced" / "not reproduced" / "reproduced for ..., not for ...",
     "conditions": the assumptions it rests on (what the paper leaves unstated),
     "numbers": {name: float or str}, "holds": 1/0 (or nan: undecided) at the book's defaults}

Nothing here is typed by hand: each verdict is decided by a comparison of numbers computed by
the scenes (:mod:`vibrocontact.scenes.ukp`, :mod:`vibrocontact.scenes.vibromotor`), the magnetic
circuit (:mod:`vibrocontact.transducer`) and the eddy-current model (:mod:`vibrocontact.eddy`),
at resolutions shown to be converged. The UKP's studies go through the cached sweeps, so a
second call (another chapter) reads them from disk.

Thresholds (stated with each verdict): a change is "little" below :data:`LITTLE`; a mean
velocity is "non-negative" if its minimum is above ``-RESOLUTION_TOLERANCE`` times its peak.
"""
from __future__ import annotations

import importlib
import math

import numpy as np

from . import eddy, transducer

# the modules (``vibrocontact.scenes.ukp`` is also the name of the scene function)
ukp = importlib.import_module("vibrocontact.scenes.ukp")
vm = importlib.import_module("vibrocontact.scenes.vibromotor")
breakdown = importlib.import_module("vibrocontact.studies.ukp_breakdown")
show_progress = importlib.import_module("vibrocontact.sweep").show_progress

#: A relative change below this counts as "little" / "hardly matters".
LITTLE = 0.05
#: Modulation depths of Fig. 4a (at gamma = 40) and gammas of Fig. 4b.
ALPHAS = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)
GAMMAS = tuple(float(g) for g in range(0, 101, 10))
#: Velocity scales of beta in (20): the default (beta in s/m for the illustrative ferrite)
#: and one at which the falling branch lies within the feet's slip speeds.
VELOCITY_SCALES = (ukp.DEFAULT_VELOCITY_SCALE, 0.06)
#: Run length after the burst for the gamma sweeps (a run still moving then: breakdown).
GAMMA_COAST = 150.0
#: Retries of a failed run in the gamma sweeps (see :func:`vibrocontact.scenes.ukp.ukp`).
GAMMA_RETRIES = 2
#: Second damping value of the optimum check (where the paper's 0.019 comes out best).
OPTIMUM_DAMPINGS = (0.055, ukp.DEFAULT_DAMPING)


def _record(key, claim, reference, verdict, conditions, numbers, holds):
    return dict(key=key, claim=claim, reference=reference, verdict=verdict,
                conditions=conditions, numbers=numbers,
                holds=float(holds) if holds is not None else math.nan)


def _join(values, fmt="{:g}"):
    return ", ".join(fmt.format(v) for v in values) if len(values) else "none"


# ------------------------------------------------------------------ the UKP


def ukp_studies(progress=None) -> dict:
    """All UKP computations the verdicts use (cached sweeps; see the module docstring)."""
    progress = show_progress(progress)
    burst = 5 * 2 * math.pi
    # a run that fails three times is a gap (more retries of the same failure cost time)
    cap = dict(max_time=burst + GAMMA_COAST, max_retries=GAMMA_RETRIES)
    gamma_sweeps, thresholds, failures = {}, {}, {}
    for s in VELOCITY_SCALES:
        gamma_sweeps[s] = ukp.sweep("gamma", GAMMAS, progress, velocity_scale=s, **cap)
        thresholds[s], tried = breakdown.breakdown_gamma(np.arange(0.0, 201.0, 10.0), 1.0,
                                                         progress, velocity_scale=s, **cap)
        failures[s] = sorted({g for g, ok in tried if ok is None}
                             | set(gamma_sweeps[s]["values"][gamma_sweeps[s]["failed"]]))
    return dict(
        time=ukp.time_convergence(progress=progress),
        elements=ukp.element_convergence(progress=progress),
        damping=ukp.damping_map(progress=progress),
        friction=ukp.friction_frequency_map(progress=progress),
        optimum={d: ukp.sweep("kf_fn", ukp.MAP_KF_FN, progress, damping=d)
                 for d in OPTIMUM_DAMPINGS},
        alpha=ukp.sweep("alpha", ALPHAS, progress, gamma=40.0),
        gamma=gamma_sweeps, breakdown=thresholds, gamma_failures=failures)


def mean_velocity_signs(study: dict, steps_per_period: int, elements=(10, 20)) -> dict:
    """``{elements: (min/peak, non-negative?)}`` of the mean velocity at one rung of a
    :func:`~vibrocontact.scenes.ukp.time_convergence` study; non-negative means a minimum
    above ``-RESOLUTION_TOLERANCE`` times the peak."""
    j = list(study["ladder"]).index(int(steps_per_period))
    out = {}
    for e in elements:
        i = list(study["elements"]).index(int(e))
        ratio = study["values"]["mean_velocity_min"][i, j] / study["mean_velocity_max"][i, j]
        out[int(e)] = (float(ratio), bool(ratio >= -ukp.RESOLUTION_TOLERANCE))
    return out


def finer_band(dmap) -> tuple[str, dict, float]:
    """Text of where "finer models step further" holds, per damping form (forms with the
    same band are named together)."""
    numbers, bands = {}, {}
    mu = dmap["dampings"]
    k_default = int(np.argmin(np.abs(mu - ukp.DEFAULT_DAMPING)))
    holds_default = math.nan
    for form in dmap["forms"]:
        flag = ukp.finer_steps_further(dmap[form]["psi_max"], dmap["elements"])
        yes, no, none = mu[flag == 1], mu[flag == 0], mu[np.isnan(flag)]
        text = (f"reproduced at mu~ = {_join(yes)}; not at {_join(no)}"
                + (f"; no step at {_join(none)}" if none.size else ""))
        bands.setdefault(text, []).append(form)
        numbers[f"{form}: reproduced at mu~"] = _join(yes)
        if form == "mass":
            holds_default = flag[k_default]
    if len(bands) == 1:
        (text, forms), = bands.items()
        return f"{text} (every damping shape)", numbers, holds_default
    parts = [f"C {', '.join(forms)}: {text}" for text, forms in bands.items()]
    return "; ".join(parts), numbers, holds_default


def ukp_records(studies: dict | None = None) -> list[dict]:
    """The records of the UKP's claims (paper, Figs. 2 and 4 and the text around them)."""
    st = ukp_studies() if studies is None else studies
    time, size, dmap, fmap = st["time"], st["elements"], st["damping"], st["friction"]
    spp = ukp.DEFAULT_STEPS_PER_PERIOD
    j = list(time["ladder"]).index(spp)
    psi = {int(e): float(time["values"]["psi_max"][i, j])
           for i, e in enumerate(time["elements"])}
    ref = size["reference_psi_max"]
    base = (f"mu~ = {ukp.DEFAULT_DAMPING:g}, C = mu~ M (the paper gives neither), "
            f"{spp} steps per period (converged)")
    records = []

    # 1: one element only qualitatively right
    off = psi[1] / ref - 1
    mass = dmap["mass"]["psi_max"]
    e1, e20 = list(dmap["elements"]).index(1), list(dmap["elements"]).index(20)
    moving = mass[:, e1] >= ukp.STEP_FLOOR
    offs = mass[moving, e1] / mass[moving, e20] - 1
    records.append(_record(
        "ukp-one-element", "The one-element model is only qualitatively like the finer ones.",
        "paper, Fig. 2", "reproduced" if abs(off) > LITTLE else "not reproduced",
        base + f"; 'qualitatively' read as more than {100 * LITTLE:g} % off",
        {"psi_max, 1 element": psi[1], "psi_max, fine-mesh reference": ref,
         "offset of 1 element": off,
         "offset against 20 elements over the mu~ map": f"{100 * offs.min():+.0f} % to "
                                                         f"{100 * offs.max():+.0f} %"},
        abs(off) > LITTLE))

    # 2: finer models give a larger step
    band, numbers, holds = finer_band(dmap)
    numbers.update({"psi_max 1/10/20 elements": f"{psi[1]:.3f} / {psi[10]:.3f} / "
                                                f"{psi[20]:.3f}"})
    records.append(_record(
        "ukp-finer-larger", "Finer models (10, 20 elements) give a larger step than one "
        "element.", "paper, Fig. 2", band,
        f"damping value mu~ and shape unstated in the paper: mapped; "
        f"{dmap['steps_per_period']} steps per period", numbers, holds))

    # 3: mean velocity non-negative with finer models
    signs = mean_velocity_signs(time, spp)
    coarse = mean_velocity_signs(time, int(time["ladder"][0]))
    ok = [e for e, (_, s) in signs.items() if s]
    bad = [e for e, (_, s) in signs.items() if not s]
    verdict = ("reproduced" if not bad else "not reproduced" if not ok else
               f"reproduced for {_join(ok)} elements, not for {_join(bad)}")
    records.append(_record(
        "ukp-mean-velocity", "With finer models the mean velocity stays non-negative.",
        "paper, Fig. 2", verdict,
        base + f"; non-negative: minimum above -{100 * ukp.RESOLUTION_TOLERANCE:g} % of "
        f"the peak",
        {**{f"min/peak, {e} elements": r for e, (r, _) in signs.items()},
         **{f"min/peak, {e} elements, {int(time['ladder'][0])} steps/period": r
            for e, (r, _) in coarse.items()}},
        not bad))

    # 4: resonance at omega~ = 1
    w = fmap["omegas"]
    k19 = list(fmap["kf_fns"]).index(ukp.PAPER_KF_FN)
    peaks = {e: float(w[np.nanargmax(fmap[e]["psi_max"][k19])]) for e in fmap["elements"]}
    spacing = float(np.min(np.diff(w)))
    at_one = [e for e, p in peaks.items() if abs(p - 1.0) <= LITTLE + 1e-12]
    off_one = [e for e in peaks if e not in at_one]
    modes = {e: ukp.first_elastic_frequency(e) for e in peaks}
    records.append(_record(
        "ukp-resonance", "The step's amplitude-frequency characteristic peaks at the "
        "resonance omega~ = 1.", "paper, text before Fig. 2",
        ("reproduced" if not off_one else
         "not reproduced" if not at_one else
         f"reproduced for {_join(at_one)} element(s), not for {_join(off_one)}"),
        base + f"; k_f F_N = {ukp.PAPER_KF_FN}; 'at' read as within {100 * LITTLE:g} % "
        f"(omega~ grid spacing {spacing:g})",
        {**{f"largest step at omega~, {e} el.": p for e, p in peaks.items()},
         **{f"first elastic mode, {e} el.": m for e, m in modes.items()}},
        not off_one))

    # 5: k_f F_N = 0.019 optimal
    best = {}
    for d, s in st["optimum"].items():
        best[d] = float(s["values"][np.nanargmax(s["psi_max"])])
    yes = [d for d, b in best.items() if math.isclose(b, ukp.PAPER_KF_FN)]
    no = [d for d in best if d not in yes]
    records.append(_record(
        "ukp-optimal-friction", "k_f F_N = 0.019 (with F = k_f F_N/2) is optimal.",
        "paper, text before Fig. 2",
        ("reproduced" if not no else "not reproduced" if not yes else
         f"reproduced for mu~ = {_join(yes)}, not for mu~ = {_join(no)}"),
        f"'optimal' read as the longest step; omega~ = 1, {ukp.DEFAULT_ELEMENTS} elements, "
        f"C = mu~ M; k_f F_N grid {_join(ukp.MAP_KF_FN)}",
        {f"longest step at k_f F_N, mu~ = {d:g}": b for d, b in best.items()},
        best.get(ukp.DEFAULT_DAMPING) == ukp.PAPER_KF_FN))

    # 6: alpha hardly matters
    a = st["alpha"]
    change = float(np.ptp(a["psi_max"]) / a["psi_max"][0])
    records.append(_record(
        "ukp-alpha", "The modulation depth alpha of the normal force hardly changes the step.",
        "paper, Fig. 4a", "reproduced" if change < LITTLE else "not reproduced",
        base + f"; gamma = 40; 'hardly' read as below {100 * LITTLE:g} %",
        {"psi_max change over alpha = 0..1": change}, change < LITTLE))

    # 7: gamma matters little until breakdown
    ok_scales, bad_scales, open_scales, numbers = [], [], [], {}
    for s, sw in st["gamma"].items():
        g_c = st["breakdown"][s]
        below = sw["values"] < (g_c if np.isfinite(g_c) else np.inf)
        ch = float(np.nanmax(np.abs(sw["psi_max"][below] / sw["psi_max"][0] - 1)))
        numbers[f"breakdown gamma, s = {s:.4g}"] = float(g_c)
        numbers[f"largest change below it, s = {s:.4g}"] = ch
        numbers[f"gammas at which the integrator failed, s = {s:.4g}"] = \
            _join(st["gamma_failures"][s])
        failed = st["gamma_failures"][s]
        if np.isfinite(g_c):
            (ok_scales if ch < LITTLE else bad_scales).append(s)
        elif failed:         # no breakdown found because the runs beyond it failed
            open_scales.append((s, min(failed)))
        else:
            bad_scales.append(s)
    parts = []
    if ok_scales:
        parts.append(f"reproduced for s = {_join(ok_scales, '{:.4g}')}")
    if bad_scales:
        parts.append(f"not for s = {_join(bad_scales, '{:.4g}')}")
    for s, g in open_scales:
        parts.append(f"undecided for s = {s:.4g} (the integrator fails from gamma = {g:g})")
    text = ("reproduced" if parts == [f"reproduced for s = {_join(ok_scales, '{:.4g}')}"]
            else "not reproduced" if not ok_scales and not open_scales else "; ".join(parts))
    records.append(_record(
        "ukp-gamma", "gamma of the friction law (paper, eq. (20)) changes the step little until "
        "breakdown.", "paper, Fig. 4b", text,
        base + "; the velocity unit of beta = 10 is unstated: beta acts on s times the "
        "scene's velocity; a breakdown is required within gamma <= 200; runs the "
        "integrator could not solve are left out",
        numbers, ukp.DEFAULT_VELOCITY_SCALE in ok_scales))
    return records


# ------------------------------------------------------------------ the magnetic circuit


def transducer_records() -> list[dict]:
    """The records of the printed (15) and (19) under both readings of ``h``."""
    import sympy as sp
    from sympy.physics import units as u

    readings = transducer.h_readings()
    gap, sup = readings["air gap"], readings["ferrite supports"]
    over = gap["printed_over_circuit"]
    records = [_record(
        "ukp-eq15", "The magnetic pull on each support is the printed formula.",
        "paper, eq. (15)",
        (f"h = air gap: the printed formula overstates F_N {over:.2f} times; "
         f"h = height of ferrite supports on the plate: exact "
         f"(ratio {sup['printed_over_circuit']:.3f})"),
        "linear ferrite, plate reluctance and leakage neglected; illustrative ferrite "
        f"(air gap {1e6 * gap['h_m']:g} um, supports {1e3 * sup['h_m']:g} mm)",
        {"F_N/I^2, air gap [N/A^2]": gap["F_N_per_A2"],
         "printed formula/I^2, same h [N/A^2]": gap["printed_F_N_per_A2"],
         "F_N/I^2, ferrite supports [N/A^2]": sup["F_N_per_A2"],
         "I_c for the paper's case, air gap [A]": gap["bias_current_A"],
         "I_c for the paper's case, supports [A]": sup["bias_current_A"]},
        None)]
    # (19) as printed: n I / (mu0 (l + 2 h S1/S2)); its unit
    printed_unit = sp.simplify(u.ampere / (u.henry / u.meter * u.meter))
    is_field = sp.simplify(printed_unit / (u.ampere / u.meter)) == 1
    h_ratio = gap["printed_H_per_A"] / gap["H_per_A"]
    records.append(_record(
        "ukp-eq19", "The core field is H = I n/(mu0 (l + 2h S1/S2)).", "paper, eq. (19)",
        (f"misprinted: its unit is {printed_unit} (not A/m); without 1/mu0 it is exact "
         f"for ferrite supports and {h_ratio:.2f} times too large for an air gap"),
        "as for paper, eq. (15)", {"unit of the printed form": str(printed_unit),
                    "printed/derived H, air gap (1/mu0 dropped)": h_ratio,
                    "printed/derived H, supports (1/mu0 dropped)":
                        sup["printed_H_per_A"] / sup["H_per_A"]},
        is_field))
    return records


def eddy_records() -> list[dict]:
    """The record of the eddy-current claim "(18) is 33 % larger than (15)"."""
    B, f, b, rho, V = 1.0, 50.0, 1e-3, 5e-7, 1e-6  # any values: the ratio is exact
    ratio = float(eddy.tube_loss(B, f, b, rho, V) / eddy.classical_loss(B, f, b, rho, V))
    of_18 = (ratio - 1) / ratio
    of_15 = ratio - 1
    reads_33 = abs(of_18 - 0.33) < 0.005
    return [_record(
        "eddy-33", "The current-tube loss is 33 % larger than the classical loss.",
        "paper (first article), eqs. (15), (18)",
        (f"reproduced only as (tube - classical)/tube = {100 * of_18:.1f} %; relative to the "
         f"classical loss it is "
         f"{100 * of_15:.0f} % larger"),
        "low-frequency limit (sheet thin against the skin depth)",
        {"tube/classical": ratio, "(tube - classical)/tube": of_18,
         "(tube - classical)/classical": of_15}, reads_33)]


# ------------------------------------------------------------------ the vibromotor


def vibromotor_studies(progress=None) -> dict:
    """The vibromotor computations the verdicts use (cached sweeps)."""
    progress = show_progress(progress)
    # the same calls as the vibromotor chapter's, so that they are read from the cache
    out = dict(convergence={0.0: vm.steps_convergence(phi=0.0, progress=progress),
                            vm.DEFAULT_PHI_DEG: vm.steps_convergence(progress=progress)})
    from .sweep import sweep

    angles = (0.0, vm.DEFAULT_PHI_DEG)
    runs = sweep(vm.link_point, [dict(phi=math.radians(p), steps=500, span=10.0)
                                 for p in angles], progress=False).values
    out["paper_steps"] = dict(zip(angles, runs))
    # the sign of F_y in (21): preload with the printed +F_y
    fn = {}
    for phi in (0.0, vm.DEFAULT_PHI_DEG):
        sc = vm.setup(phi=math.radians(phi))
        printed = sc.preload.copy()
        printed[sc.tip_v] = -printed[sc.tip_v]
        n = sc.model.n
        A = np.zeros((n + 2, n + 2))
        A[:n, :n] = sc.model.K
        A[:n, n] = sc.contact.normal
        A[:n, n + 1] = -sc.contact.tangent
        A[n, :n] = sc.contact.normal
        A[n + 1, sc.link] = 1.0
        sol = np.linalg.solve(A, np.concatenate([printed, [sc.contact.gap, 0.0]]))
        fn[phi] = (float(sol[n]), sc.normal_force0)
    out["preload"] = fn
    return out


def vibromotor_records(studies: dict | None = None) -> list[dict]:
    """The records of the vibromotor's claims (paper, eq. (21), Fig. 6 and its text)."""
    st = vibromotor_studies() if studies is None else studies
    records = []
    fn = st["preload"]
    pulls_off = all(printed < 0 for printed, _ in fn.values())
    records.append(_record(
        "vm-fy-sign", "The load vector carries +F_y in the tip's v row.",
        "paper, eq. (21)",
        "not as printed: with the printed contact rows +F_y pulls the tip off the link "
        "(F_N < 0)" if pulls_off else "consistent with the printed contact rows",
        "contact rows (paper, eq. (22)) and the admissible side P_N U <= d0 (paper, "
        "eq. (2a)) as printed",
        {**{f"F_N with +F_y, phi = {p:g} deg [F_x]": a for p, (a, _) in fn.items()},
         **{f"F_N with -F_y, phi = {p:g} deg [F_x]": b for p, (_, b) in fn.items()}},
        not pulls_off))
    stable, accurate, numbers = [], [], {}
    for phi, c in st["paper_steps"].items():
        ref = st["convergence"][phi]["link_step"][-1]
        err = abs(c["link_step"] / ref - 1)
        ok = (c["energy_rise"] <= vm.ENERGY_TOLERANCE
              and c["penetration"] <= vm.PENETRATION_TOLERANCE)
        stable.append(ok)
        accurate.append((phi, err))
        numbers[f"link step error, 500 steps, phi = {phi:g} deg"] = float(err)
        numbers[f"forced-stick steps, phi = {phi:g} deg"] = int(c["forced_stick_steps"])
        numbers[f"converged steps over {vm.DEFAULT_SPAN:g} T, phi = {phi:g} deg"] = \
            int(st["convergence"][phi]["converged"])
    good = [p for p, e in accurate if e <= 0.01]
    bad = [p for p, e in accurate if e > 0.01]
    verdict = ("stable: " + ("reproduced" if all(stable) else "not reproduced")
               + "; accurate to 1 %: "
               + ("reproduced" if not bad else "not reproduced" if not good else
                  f"reproduced at phi = {_join(good)} deg, not at {_join(bad)} deg"))
    records.append(_record(
        "vm-500-steps", "The step works stably with about 500 integration points.",
        "paper, text after Fig. 6", verdict,
        "500 steps over 10 T (the span is unstated); the contact angle is unstated: "
        f"phi = 0 and the default {vm.DEFAULT_PHI_DEG:g} deg (the pair opens and strikes); "
        "stable: no energy growth, no penetration", numbers, all(stable)))
    return records


# ------------------------------------------------------------------ the integrator


#: (beta0, beta1) settings of the order study: trapezoidal (the default), Fox-Goodwin, and
#: two with beta1 > 1/2 (unconditionally stable, dissipative).
ORDER_SETTINGS = ((0.5, 0.5), (1 / 6, 0.5), (0.6, 0.6), (0.5, 0.6))
#: An observed order at least this counts as "second order".
SECOND_ORDER = 1.8
#: The step as printed is "less accurate" when its error at the finest step is this many
#: times that of the corrected step (an order from 4 points misses an erratic error).
WORSE = 5.0


def integrator_studies() -> dict:
    """The runs behind the integrator's records (:mod:`vibrocontact.studies.gn22_claims` and
    :mod:`vibrocontact.studies.paper_step`): a few seconds once the kernels are compiled."""
    from .studies import gn22_claims as G, paper_step as PS

    return dict(
        order={s: G.order_study(*s) for s in ORDER_SETTINGS},
        stability=G.stability_study(),
        energy={(b0, b1, n): G.energy_drift(b0, b1, n)
                for b0, b1 in ((0.5, 0.5), (0.6, 0.6)) for n in (32, 64)},
        impact={k: G.impact_energy(10, k) for k in (4, 8)},
        events=PS.event_correction_orders(),
        passes=PS.iteration_share(PS.single_pair_runs(**PS.PAPER)))


def _setting(b0, b1):
    return f"(beta0, beta1) = ({b0:.3g}, {b1:.3g})"


def _settings(rows):
    return "(beta0, beta1) = " + ", ".join(f"({r['beta0']:.3g}, {r['beta1']:.3g})"
                                           for r in rows)


def integrator_records(studies: dict | None = None) -> list[dict]:
    """The records of the paper's claims about its step: order, stability, energy of the
    base scheme (the GN22 chapter), the order of the step as printed and the "no iteration
    with one pair" remark (the verification chapter)."""
    from .studies import gn22_claims as G

    st = integrator_studies() if studies is None else studies
    records = []

    # order of the base scheme
    order = st["order"]
    second = [s for s, o in order.items() if o["order"] >= SECOND_ORDER]
    first = [s for s in order if s not in second]
    numbers = {f"observed order, {_setting(*s)}": o["order"] for s, o in order.items()}
    numbers["every order converged (last two halvings agree)"] = \
        "yes" if all(o["converged"] for o in order.values()) else "no"
    b1_second = sorted({b1 for _, b1 in second})
    b1_first = sorted({b1 for _, b1 in first})
    records.append(_record(
        "gn22-order", "The base scheme, generalised Newmark with m = 2, is second order.",
        "paper, text after eq. (2)",
        ("reproduced" if not first else
         f"reproduced for beta1 = {_join(b1_second)}, not for beta1 = {_join(b1_first)} "
         f"(first order)"),
        "unit oscillator x'' + x = 0 over 4 periods, 32 to 1024 steps per period; "
        f"error: largest |x - cos t|; 'second order' read as an observed order >= "
        f"{SECOND_ORDER:g}; the paper's beta0, beta1 are not printed (default 1/2, 1/2)",
        numbers, (0.5, 0.5) in second))

    # stability
    rows = st["stability"]
    unconditional = [r for r in rows if math.isinf(r["limit"])]
    conditional = [r for r in rows if 0 < r["limit"] < math.inf]
    unstable = [r for r in rows if r["limit"] == 0]
    agree = all(r["limit"] == r["closed_form"] or
                math.isclose(r["limit"], r["closed_form"], rel_tol=1e-8) for r in rows)
    parts = []
    if unconditional:
        parts.append("at any step for " + _settings(unconditional))
    if conditional:
        parts.append("up to omega dt = sqrt(2/(beta1 - beta0)) for " + _settings(conditional))
    verdict = "reproduced " + "; ".join(parts)
    if unstable:
        verdict += "; not for " + _settings(unstable) + " (beta1 < 1/2)"
    numbers = {f"limit of omega dt, {_setting(r['beta0'], r['beta1'])}": r["limit"]
               for r in rows}
    numbers["numerical limits equal the closed form"] = "yes" if agree else "no"
    for r in conditional:
        numbers[f"max x/x0 at 1.02 x the limit, {_setting(r['beta0'], r['beta1'])}"] = \
            r["growth_above"]
    default = next(r for r in rows if (r["beta0"], r["beta1"]) == (0.5, 0.5))
    records.append(_record(
        "gn22-stability", "The base scheme integrates the structure stably.",
        "paper, text after eq. (2)", verdict,
        f"undamped modes; stable: spectral radius of the one-step map <= 1 + 1e-9 up to "
        f"omega dt = {G.OMEGA_SEARCH:g}, bisected to 1e-10; the paper's beta0, beta1 are not "
        f"printed (default 1/2, 1/2)",
        numbers, math.isinf(default["limit"])))

    # energy
    en, imp = st["energy"], st["impact"]
    conserved = all(abs(en[(0.5, 0.5, n)]) < 1e-12 for n in (32, 64))
    no_rise = all(v["largest_rise"] < 1e-12 for v in imp.values())
    lost = {k: v["lost"] for k, v in imp.items()}
    verdict = ("reproduced: " if conserved and no_rise else "not reproduced: ") + (
        "beta1 = 1/2 conserves the energy between impacts, an impact removes "
        f"{100 * lost[4]:.2f} % of it and no step adds any; beta1 = 0.6 also "
        f"dissipates {100 * -en[(0.6, 0.6, 64)]:.3g} % over 100 periods at 64 steps each")
    records.append(_record(
        "gn22-energy", "The step adds no energy: impacts are perfectly plastic (zero "
        "right-hand sides in the constraints).", "paper, text after eq. (2)", verdict,
        "undamped unit oscillator over 100 periods; a 10-element free bar hitting a wall "
        "at 4 and 8 steps per element transit; 'adds no energy': no rise above 1e-12 of "
        "E(0)",
        {**{f"energy change, {_setting(b0, b1)}, {n} steps/period": v
            for (b0, b1, n), v in en.items()},
         **{f"largest one-step rise, bar, {k} steps/element": v["largest_rise"]
            for k, v in imp.items()},
         **{f"energy lost at the impact, {k} steps/element": v for k, v in lost.items()}},
        conserved and no_rise))

    # the step as printed: order with and without the event corrections
    ev = st["events"]
    without = {n: o for n, (_, _, o) in ev["without"].items()}
    with_ = {n: o for n, (_, _, o) in ev["with"].items()}
    ratio = {n: float(ev["without"][n][1][-1] / ev["with"][n][1][-1]) for n in without}
    first = [n for n in without if without[n] < SECOND_ORDER]
    larger = [n for n in without if n not in first and ratio[n] > WORSE]
    same = [n for n in without if n not in first and n not in larger]
    parts = []
    if first:
        parts.append("first order in " + ", ".join(first))
    if larger:
        parts.append("errors " + ", ".join(f"{ratio[n]:.0f}x" for n in larger)
                     + " larger at the finest step in " + ", ".join(larger))
    verdict = ("reproduced" if not (first or larger) else
               "not as printed: " + "; ".join(parts)
               + "; fitted orders with the event corrections: "
               + ", ".join(f"{o:.2f} ({n})" for n, o in with_.items()))
    if same and (first or larger):
        verdict += "; no loss of accuracy as printed in " + ", ".join(same)
    records.append(_record(
        "paper-step-order", "The step keeps the order of its base scheme with friction "
        "pairs.", "paper, algorithm (table)", verdict,
        "the step as printed: contact_solve = 'paper', event_corrections = False; the "
        f"verification chapter's exact solutions; 4 time steps; 'larger': more than "
        f"{WORSE:g} times the error with the corrections",
        {**{f"order as printed, {n}": o for n, o in without.items()},
         **{f"order with event corrections, {n}": o for n, o in with_.items()},
         **{f"error as printed / with corrections, finest dt, {n}": r
            for n, r in ratio.items()}},
        not (first or larger)))

    # one pair needs no iteration
    ps = st["passes"]
    records.append(_record(
        "paper-one-pair", "With one Coulomb pair the contact forces of each step are found "
        "without iteration.", "paper, conclusions",
        ("reproduced" if ps["iterating"] == 0 else
         f"not literally: {100 * ps['share']:.2f} % of the steps take a second pass, "
         f"{ps['at events']} of {ps['iterating']} at a change of the pair's state; every "
         f"other step takes one"),
        "the step as printed (contact_solve = 'paper', event_corrections = False) on the "
        "verification chapter's single-pair friction cases; one pass = one solve of the "
        "step's multipliers",
        {"steps": ps["steps"], "steps with more than one pass": ps["iterating"],
         "of which at a state change": ps["at events"],
         "largest passes in a step": max((k for c in ps["per case"].values()
                                          for k in (1, 2, 3, 4) if c[k]), default=0)},
        ps["iterating"] == 0))
    return records


def all_records(ukp_study=None, vibromotor_study=None, integrator_study=None) -> list[dict]:
    """Every record: the integrator, the UKP, the magnetic circuit, the eddy-current loss,
    the vibromotor."""
    return (integrator_records(integrator_study) + ukp_records(ukp_study)
            + transducer_records() + eddy_records() + vibromotor_records(vibromotor_study))


def _cell(text: str) -> str:
    return str(text).replace("|", "/").replace("\n", " ")


#: Plain-text names in the records and their math for the rendered tables (longest first).
_MATH = (("sqrt(2/(beta1 - beta0))", r"$\sqrt{2/(\beta_1-\beta_0)}$"),
         ("(beta0, beta1)", r"$(\beta_0, \beta_1)$"), ("omega dt", r"$\omega\Delta t$"),
         ("beta0", r"$\beta_0$"), ("beta1", r"$\beta_1$"),
         ("x'' + x = 0", r"$\ddot x + x = 0$"), ("|x - cos t|", r"$\lvert x - \cos t\rvert$"),
         ("C = mu~ M", r"$C = \tilde\mu M$"), ("1/mu0", r"$1/\mu_0$"),
         ("mu~", r"$\tilde\mu$"), ("omega~", r"$\tilde\omega$"), ("k_f F_N", r"$k_fF_N$"),
         ("psi_max", r"$\psi_{max}$"), ("mu0", r"$\mu_0$"), ("F_N", r"$F_N$"),
         ("F_y", r"$F_y$"), ("alpha", r"$\alpha$"), ("gamma", r"$\gamma$"),
         ("beta", r"$\beta$"), ("phi", r"$\varphi$"), ("P_N U <= d0", r"$P_NU \le d_0$"))


def as_math(text: str) -> str:
    """A record's plain text with its symbols as MyST math (for the rendered tables)."""
    import re

    text = str(text)
    for plain, tex in _MATH:
        text = re.sub(r"(?<![\w$\\])" + re.escape(plain) + r"(?![\w~])", lambda _: tex, text)
    return text


def table_markdown(records) -> str:
    """A Markdown table of the records: claim, reference, verdict, conditions."""
    lines = ["| claim | where | verdict | conditions |", "|---|---|---|---|"]
    for r in records:
        lines.append("| " + " | ".join(as_math(_cell(r[k])) if k != "reference" else
                                        _cell(r[k]) for k in
                                        ("claim", "reference", "verdict", "conditions"))
                     + " |")
    return "\n".join(lines)


def numbers_markdown(record) -> str:
    """A two-column Markdown table of one record's numbers."""
    lines = ["| quantity | value |", "|---|---:|"]
    for name, value in record["numbers"].items():
        if isinstance(value, float):
            value = f"{value:.4g}" if np.isfinite(value) else "none found"
        lines.append(f"| {as_math(_cell(name))} | {as_math(_cell(value))} |")
    return "\n".join(lines)


# ------------------------------------------------------------------ tables and maps for the book


def _fmt(x, spec=".5g"):
    return "–" if x is None or (isinstance(x, float) and not np.isfinite(x)) else format(x, spec)


def time_table_markdown(study: dict, elements: int) -> str:
    """Markdown table of one model of a :func:`~vibrocontact.scenes.ukp.time_convergence`
    study: each quantity and its observed order against the steps per period."""
    i = list(study["elements"]).index(int(elements))
    ladder = list(study["ladder"])
    head = ("| steps/period | $\\psi_{max}$ | order | $T_{max}$ | order | "
            "min mean velocity | order |")
    lines = [head, "|---:|---:|---:|---:|---:|---:|---:|"]
    for j, spp in enumerate(ladder):
        cells = [str(spp)]
        for q, spec in (("psi_max", ".6f"), ("t_max", ".3f"), ("mean_velocity_min", ".3e")):
            cells.append(_fmt(float(study["values"][q][i, j]), spec))
            order = study["order"][q][i, j] if j < len(ladder) - 2 else math.nan
            cells.append(_fmt(float(order), ".2f"))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def order_table_markdown(order: dict) -> str:
    """Markdown table of the base scheme's order studies (:func:`integrator_studies`'s
    ``"order"``): the error at each rung and the observed order between rungs, per setting."""
    settings = list(order)
    steps = order[settings[0]]["steps"]
    head = "| steps/period | " + " | ".join(
        f"$(\\beta_0, \\beta_1) = ({b0:.3g}, {b1:.3g})$: error | order" for b0, b1 in settings)
    lines = [head + " |", "|---:|" + "---:|---:|" * len(settings)]
    for j, n in enumerate(steps):
        cells = [str(int(n))]
        for s in settings:
            o = order[s]
            cells.append(f"{o['errors'][j]:.3e}")
            cells.append(_fmt(float(o["local_orders"][j - 1]), ".2f") if j else "–")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def steps_table_markdown(study: dict) -> str:
    """Markdown table of a :func:`~vibrocontact.scenes.vibromotor.steps_convergence` study."""
    lines = ["| steps | $\\Delta t/T$ | link step $\\bar u_0$ | error | order | forced |",
             "|---:|---:|---:|---:|---:|---:|"]
    n = len(study["steps"])
    for j, steps in enumerate(study["steps"]):
        order = study["order"][j] if j < n - 2 else math.nan
        lines.append(f"| {int(steps)} | {study['span'] / steps:.2e} | "
                     f"{study['link_step'][j]:+.6f} | {100 * study['error'][j]:.3f} % | "
                     f"{_fmt(float(order), '.2f')} | {int(study['forced'][j])} |")
    return "\n".join(lines)


def plot_damping_map(dmap: dict):
    """psi_max over (mu~, elements) for each damping shape; + where 10 and 20 elements step
    further than one element, - where they do not, blank where there is no step."""
    import matplotlib.pyplot as plt

    forms = dmap["forms"]
    fig, axes = plt.subplots(1, len(forms), figsize=(10.0, 3.6), constrained_layout=True)
    mu, el = dmap["dampings"], dmap["elements"]
    for ax, form in zip(np.atleast_1d(axes), forms):
        psi = dmap[form]["psi_max"]
        im = ax.imshow(psi, origin="lower", aspect="auto", cmap="viridis")
        flag = ukp.finer_steps_further(psi, el)
        for k in range(len(mu)):
            if np.isfinite(flag[k]):
                ax.text(len(el) - 0.5, k, "+" if flag[k] else "−", ha="left", va="center",
                        fontsize=12, color="tab:green" if flag[k] else "tab:red",
                        clip_on=False)
            for e in range(len(el)):
                ax.text(e, k, f"{psi[k, e]:.2f}", ha="center", va="center", fontsize=7,
                        color="w" if psi[k, e] < 0.6 * np.nanmax(psi) else "k")
        ax.set_xticks(range(len(el)), [str(e) for e in el])
        ax.set_yticks(range(len(mu)), [f"{m:g}" for m in mu])
        ax.set_xlabel("elements")
        ax.set_title(f"C {form}", fontsize=10)
        fig.colorbar(im, ax=ax, shrink=0.8, label=r"$\psi_{max}$")
    np.atleast_1d(axes)[0].set_ylabel(r"damping $\tilde\mu$")
    return fig


def plot_friction_map(fmap: dict):
    """psi_max over (k_f F_N, omega~) for each model; circles: the largest step of each row."""
    import matplotlib.pyplot as plt

    models = fmap["elements"]
    fig, axes = plt.subplots(1, len(models), figsize=(10.0, 3.6), constrained_layout=True)
    kf, w = fmap["kf_fns"], fmap["omegas"]
    for ax, e in zip(np.atleast_1d(axes), models):
        psi = fmap[e]["psi_max"]
        im = ax.imshow(psi, origin="lower", aspect="auto", cmap="viridis")
        best = np.nanargmax(psi, axis=1)
        ax.plot(best, range(len(kf)), "o", mfc="none", mec="w", ms=10)
        ax.axvline(list(w).index(1.0), color="w", lw=0.8, ls="--")
        ax.set_xticks(range(len(w)), [f"{x:g}" for x in w])
        ax.set_yticks(range(len(kf)), [f"{x:g}" for x in kf])
        ax.set_xlabel(r"$\tilde\omega$")
        ax.set_title(f"{e} element{'s' if e > 1 else ''}", fontsize=10)
        fig.colorbar(im, ax=ax, shrink=0.8, label=r"$\psi_{max}$")
    np.atleast_1d(axes)[0].set_ylabel(r"$(k_fF_N)\tilde{}$")
    return fig
