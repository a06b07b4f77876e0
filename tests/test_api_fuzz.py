"""Bad input to the public API: every case is refused at the door with a TypeError (wrong type:
strings, numeric strings too, bools where numbers are wanted, None, lists where numbers are
wanted, unknown options) or a ValueError (bad value: NaN, infinity, out of range, wrong shape,
a contact row far off the model's scale, a run too large for the memory) whose message names the
argument; or it is in :data:`ACCEPTED`, the documented list of inputs that look odd but are
meant to work, each with its reason.

The cases are enumerated (``BAD``, one per line, each with the name its message must contain);
:func:`test_drawn_junk_scalars_are_refused_with_their_name` adds hypothesis-drawn junk for the
scalar arguments of :func:`vibrocontact.integrate`.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import assume, given, strategies as st

import vibrocontact as vc
from vibrocontact import fe, geometry

nan, inf = math.nan, math.inf

MODEL = vc.Model([[1.0]], [[1.0]])
MODEL2 = vc.Model(np.eye(2), np.diag([1.0, 2.0]))
WALL = vc.Contact(normal=[1.0], gap=0.5)
FLOOR = vc.Contact(tangent=[1.0], friction=0.3, normal_force=1.0)
RUN = dict(model=MODEL, contacts=[WALL], u0=[0.0], v0=[1.0], t_end=0.1, dt=0.01)


def run(method="constraint", **change):
    """integrate() with one argument or option changed from a small valid run."""
    args = dict(RUN)
    if method != "constraint":
        args["contacts"] = [FLOOR]
    args.update({k: change.pop(k) for k in list(change) if k in RUN})
    if method == "penalty":
        change.setdefault("tangent_stiffness", 1e3)
    return vc.integrate(**args, method=method, **change)


def contact(**change):
    pair = dict(tangent=[1.0], normal=[1.0], gap=0.5, friction=0.3)
    pair.update(change)
    return vc.Contact(**pair)


def floor(**change):
    pair = dict(tangent=[1.0], friction=0.3, normal_force=1.0)
    pair.update(change)
    return vc.Contact(**pair)


# junk for an argument that wants a real number: (label, value)
NOT_A_NUMBER = [("str", "abc"), ("numeric-str", "0.5"), ("True", True), ("False", False),
                ("None", None), ("list", [0.5]), ("complex", 1j), ("dict", {}),
                ("ndarray-1", np.array([0.5])), ("np.bool_", np.True_)]
NOT_FINITE = [("nan", nan), ("inf", inf), ("-inf", -inf)]

BAD = []  # (id, call, name the message must contain)


def bad(case_id, call, name):
    BAD.append((case_id, call, name))


# ---- integrate: the common arguments --------------------------------------------------------------
for label, x in NOT_A_NUMBER + NOT_FINITE + [("zero", 0.0), ("negative", -0.01)]:
    bad(f"dt-{label}", lambda x=x: run(dt=x), "dt")
for label, x in NOT_A_NUMBER + NOT_FINITE + [("negative", -1.0)]:
    bad(f"t_end-{label}", lambda x=x: run(t_end=x), "t_end")
for label, x in NOT_A_NUMBER + NOT_FINITE + [("negative", -1e-9)]:
    bad(f"penetration_tolerance-{label}", lambda x=x: run(penetration_tolerance=x),
        "penetration_tolerance")
for name in ("u0", "v0"):
    for label, x in [("None", None), ("str", "abc"), ("numeric-str", "0.0"), ("True", True),
                     ("bool-list", [True]), ("str-list", ["0.0"]), ("nan", [nan]), ("inf", [inf]),
                     ("too-long", [0.0, 0.0]), ("empty", []), ("dict", {}), ("object", object()),
                     ("ragged", [[0.0], [0.0, 1.0]]), ("complex", [1j])]:
        bad(f"{name}-{label}", lambda name=name, x=x: run(**{name: x}), name)
for label, x in [("None", None), ("str", "M"), ("number", 1.0), ("list", [[1.0]]), ("dict", {}),
                 ("contact", WALL)]:
    bad(f"model-{label}", lambda x=x: run(model=x), "model")
for label, x in [("None", None), ("str", "wall"), ("number", 1.0), ("dict", {}),
                 ("list-None", [None]), ("list-str", ["wall"]), ("list-model", [MODEL]),
                 ("list-mixed", [WALL, 1.0])]:
    bad(f"contacts-{label}", lambda x=x: run(contacts=x), "contacts")
for label, x in [("None", None), ("int", 1), ("True", True), ("unknown", "bogus"),
                 ("empty", ""), ("bytes", b"constraint"), ("list", ["constraint"])]:
    bad(f"method-{label}", lambda x=x: vc.integrate(**RUN, method=x), "method")

# ---- integrate: the options of each method (names from the runners' signatures) -----------------
COMMON_BAD = {
    "beta0": NOT_A_NUMBER + NOT_FINITE + [("negative", -0.1)],
    "beta1": NOT_A_NUMBER + NOT_FINITE + [("below-half", 0.4)],
    "max_iterations": [("str", "10"), ("float", 2.5), ("float-integral", 10.0), ("True", True),
                       ("None", None), ("zero", 0), ("negative", -1), ("nan", nan),
                       ("list", [10])],
    "energy_tolerance": [("nan", nan), ("inf", inf), ("negative", -0.01), ("str", "0.01"),
                         ("True", True), ("None", None), ("list", [0.01])],
    "stop_at_rest": [("nan", nan), ("inf", inf), ("negative", -1.0), ("str", "1"),
                     ("True", True), ("list", [1.0])],
    "rest_velocity": [("zero", 0.0), ("negative", -1.0), ("nan", nan), ("str", "1e-6"),
                      ("True", True)],
}
for option, values in COMMON_BAD.items():
    for label, x in values:
        bad(f"constraint-{option}-{label}", lambda o=option, x=x: run(**{o: x}), option)
for method, option, values in [
        ("arctan", "alpha", [("zero", 0.0), ("negative", -1.0), ("nan", nan), ("str", "1e3"),
                             ("True", True), ("None", None)]),
        ("arctan", "newton_tol", [("zero", 0.0), ("nan", nan), ("str", "1e-10")]),
        ("arctan", "newton_max", [("zero", 0), ("float", 2.5), ("True", True), ("str", "30")]),
        ("arctan", "stick_velocity", [("negative", -1.0), ("nan", nan), ("str", "0.1")]),
        ("arctan", "normal_stiffness", [("negative", -1.0), ("nan", nan), ("str", "1e3"),
                                        ("one-negative", [-1.0]), ("True", True)]),
        ("arctan", "energy_tolerance", [("nan", nan), ("negative", -1.0)]),
        ("penalty", "reset", [("int", 1), ("None", None), ("unknown", "bogus"),
                              ("True", True)]),
        ("penalty", "tangent_stiffness", [("negative", -1.0), ("nan", nan), ("str", "1e3")]),
        ("penalty", "tangent_damping", [("negative", -1.0), ("inf", inf), ("None", None)]),
        ("penalty", "normal_damping", [("negative", -1.0), ("str", "0")]),
        ("penalty", "beta1", [("below-half", 0.3), ("str", "0.5")]),
        ("moreau-jean", "theta", [("below-half", 0.4), ("above-one", 1.1), ("nan", nan),
                                  ("str", "0.5"), ("True", True)]),
        ("moreau-jean", "restitution", [("negative", -0.1), ("above-one", 1.5),
                                        ("True", True), ("None", None)]),
        ("moreau-jean", "tolerance", [("zero", 0.0), ("nan", nan), ("str", "1e-12")]),
        ("moreau-jean", "max_sweeps", [("zero", 0), ("float", 1.5), ("None", None)]),
        ("moreau-jean", "stop_at_rest", [("nan", nan), ("str", "1")])]:
    for label, x in values:
        bad(f"{method}-{option}-{label}", lambda m=method, o=option, x=x: run(m, **{o: x}),
            option)
for method, option in [("constraint", "beta"), ("constraint", "max_iter"),
                       ("constraint", "theta"), ("constraint", "alpha"),
                       ("moreau-jean", "beta0"), ("moreau-jean", "max_iterations"),
                       ("arctan", "theta"), ("penalty", "alpha"), ("coulomb-plus", "dt_min")]:
    bad(f"{method}-unknown-{option}", lambda m=method, o=option: run(m, **{o: 1.0}), option)

# ---- integrate: contact rows against the model, grids, memory --------------------------------------
for scale in (1e-12, 1e-9, 1e9, 1e12):
    bad(f"row-scale-normal-{scale:g}",
        lambda s=scale: run(contacts=[vc.Contact(normal=[s], gap=0.5 * s)]), "contacts[0].normal")
    bad(f"row-scale-tangent-{scale:g}",
        lambda s=scale: run(contacts=[vc.Contact(tangent=[s], friction=0.3,
                                                 normal_force=1.0 / s)]), "contacts[0].tangent")
bad("row-scale-second-pair",
    lambda: run(contacts=[WALL, vc.Contact(normal=[1e-10], gap=1.0)]), "contacts[1].normal")
bad("row-length", lambda: run(contacts=[vc.Contact(normal=[1.0, 0.0], gap=0.5)]),
    "contacts[0].normal")
bad("row-length-tangent", lambda: run(contacts=[floor(tangent=[1.0, 0.0])]),
    "contacts[0].tangent")
bad("normal_force-array-length", lambda: run(contacts=[floor(normal_force=np.ones(3))]),
    "normal_force")
bad("normal_force-callable-negative", lambda: run(contacts=[floor(normal_force=lambda t: t - 1)]),
    "normal_force")
bad("normal_force-callable-nan", lambda: run(contacts=[floor(normal_force=lambda t: nan)]),
    "normal_force")
bad("initial-penetration", lambda: run(u0=[1.0]), "contacts[0]")
bad("memory", lambda: run(t_end=1e12, dt=1e-3), "dt")
bad("memory-names-t_end", lambda: run(t_end=1e12, dt=1e-3), "t_end")
bad("steps-overflow", lambda: run(t_end=1e300, dt=1e-300), "t_end")
bad("load-callable-shape", lambda: run(model=vc.Model([[1.0]], [[1.0]], load=lambda t: [1.0, 2.0])),
    "load")
bad("load-callable-nan", lambda: run(model=vc.Model([[1.0]], [[1.0]], load=lambda t: [nan])),
    "load")
bad("load-callable-str", lambda: run(model=vc.Model([[1.0]], [[1.0]], load=lambda t: "1")),
    "load")
bad("load-separable-nan", lambda: run(model=vc.Model([[1.0]], [[1.0]],
                                                     load=vc.SeparableLoad([1.0], lambda t: t * nan))),
    "load")
bad("load-separable-str", lambda: run(model=vc.Model([[1.0]], [[1.0]],
                                                     load=vc.SeparableLoad([1.0], lambda t: "a"))),
    "load")

# ---- Model ----------------------------------------------------------------------------------------
for name in ("M", "K", "C"):
    for label, x in [("str", "1"), ("str-matrix", [["1.0"]]), ("bool", [[True]]), ("True", True),
                     ("nan", [[nan]]), ("inf", [[inf]]), ("non-square", [[1.0, 0.0]]),
                     ("3d", np.ones((1, 1, 1))), ("complex", [[1j]]), ("ragged", [[1.0], [1.0, 2.0]]),
                     ("dict", {}), ("object", [[object()]])]:
        args = dict(M=[[1.0]], K=[[1.0]], C=None)
        args[name] = x
        bad(f"Model-{name}-{label}", lambda a=args: vc.Model(**a), name)
for name in ("K", "C"):
    args = dict(M=np.eye(2), K=np.eye(2), C=None)
    args[name] = np.eye(3)
    bad(f"Model-{name}-size", lambda a=args: vc.Model(**a), name)
    args = dict(M=np.eye(2), K=np.eye(2), C=None)
    args[name] = np.array([[1.0, 0.5], [0.0, 1.0]])
    bad(f"Model-{name}-asymmetric", lambda a=args: vc.Model(**a), name)
bad("Model-M-None", lambda: vc.Model(None, [[1.0]]), "M")
bad("Model-K-None", lambda: vc.Model([[1.0]], None), "K")
bad("Model-M-asymmetric", lambda: vc.Model([[1.0, 0.5], [0.0, 1.0]], np.eye(2)), "M")
bad("Model-M-zero-mass", lambda: vc.Model(np.diag([1.0, 0.0]), np.eye(2)), "M")
bad("Model-M-negative", lambda: vc.Model([[-1.0]], [[1.0]]), "M")
bad("Model-M-empty", lambda: vc.Model(np.zeros((0, 0)), np.zeros((0, 0))), "M")
bad("Model-M-sparse-complex", lambda: vc.Model(sp.eye(1, dtype=complex), [[1.0]]), "M")
for label, x in [("str", "abc"), ("numeric-str", "1.0"), ("True", True), ("nan", [nan]),
                 ("shape", [1.0, 2.0]), ("str-list", ["1.0"]), ("matrix", [[1.0]]),
                 ("separable-rows", vc.SeparableLoad([1.0, 2.0], np.sin))]:
    bad(f"Model-load-{label}", lambda x=x: vc.Model([[1.0]], [[1.0]], load=x), "load")

# ---- SeparableLoad --------------------------------------------------------------------------------
for label, x in [("None", None), ("str", "1"), ("str-list", ["1.0"]), ("bool", [True]),
                 ("nan", [nan]), ("inf", [inf]), ("3d", np.ones((1, 1, 1))), ("empty", [])]:
    bad(f"SeparableLoad-vectors-{label}", lambda x=x: vc.SeparableLoad(x, np.sin), "vectors")
for label, x in [("None", None), ("str", "sin"), ("number", 1.0), ("list-number", [np.sin, 2.0]),
                 ("count", [np.sin, np.cos])]:
    bad(f"SeparableLoad-functions-{label}", lambda x=x: vc.SeparableLoad([1.0], x), "functions")

# ---- Contact --------------------------------------------------------------------------------------
for name in ("normal", "tangent"):
    for label, x in [("str", "1"), ("str-list", ["1.0"]), ("bool", [True]), ("True", True),
                     ("nan", [nan]), ("inf", [inf]), ("zeros", [0.0]), ("matrix", np.eye(2)),
                     ("empty", []), ("dict", {}), ("tiny", [1e-300]), ("huge", [1e200]),
                     ("complex", [1j])]:
        bad(f"Contact-{name}-{label}", lambda n=name, x=x: contact(**{n: x}), name)
for name in ("gap", "surface_velocity"):
    for label, x in NOT_A_NUMBER + NOT_FINITE:
        bad(f"Contact-{name}-{label}", lambda n=name, x=x: contact(**{n: x}), name)
for name in ("friction", "friction_gamma"):
    for label, x in NOT_A_NUMBER + NOT_FINITE + [("negative", -0.3)]:
        bad(f"Contact-{name}-{label}", lambda n=name, x=x: contact(**{n: x}), name)
for label, x in [("below-friction", 0.1), ("nan", nan), ("inf", inf), ("str", "0.5"),
                 ("True", True), ("list", [0.5])]:
    bad(f"Contact-static_friction-{label}", lambda x=x: contact(static_friction=x),
        "static_friction")
for label, x in [("negative", -1.0), ("nan", nan), ("inf", inf), ("str", "1.0"), ("True", True),
                 ("array-negative", [1.0, -1.0]), ("array-nan", [1.0, nan]), ("2d", [[1.0]]),
                 ("str-list", ["1"])]:
    bad(f"Contact-normal_force-{label}", lambda x=x: floor(normal_force=x), "normal_force")
for label, x in [("str", "abc"), ("pair", (1.0, 2.0)), ("negative", (1.0, 2.0, -1.0)),
                 ("nan", (nan, 1.0, 1.0)), ("str-entry", ("a", 1.0, 1.0)), ("None", None),
                 ("bool-entry", (True, 1.0, 1.0)), ("number", 1.0)]:
    bad(f"Contact-friction_curve-{label}", lambda x=x: contact(friction_curve=x),
        "friction_curve")
bad("Contact-both-normal-and-force", lambda: contact(normal_force=1.0), "normal_force")
bad("Contact-neither", lambda: vc.Contact(tangent=[1.0]), "normal")
bad("Contact-force-without-tangent", lambda: vc.Contact(normal_force=1.0), "tangent")
bad("Contact-friction-without-tangent", lambda: vc.Contact(normal=[1.0], friction=0.3),
    "tangent")
bad("Contact-rows-differ", lambda: contact(tangent=[1.0, 0.0]), "tangent")

# ---- geometry -------------------------------------------------------------------------------------
for label, x in [("str", "4"), ("float", 4.0), ("True", True), ("None", None), ("zero", 0)]:
    bad(f"relative_rows-n-{label}", lambda x=x: geometry.relative_rows(x, (0, 1), None, [0, 1]),
        "n")
    bad(f"plane_rows-n-{label}", lambda x=x: geometry.plane_rows(x, (0, 1), 0.0), "n")
for label, x in [("str", "01"), ("one", (0,)), ("float", (0, 1.5)), ("str-entry", (0, "1")),
                 ("bool", (True, 1)), ("range", (0, 9)), ("same", (1, 1)), ("number", 3)]:
    bad(f"relative_rows-point_i-{label}",
        lambda x=x: geometry.relative_rows(4, x, (2, 3), [0, 1]), "point_i")
    bad(f"plane_rows-point-{label}", lambda x=x: geometry.plane_rows(4, x, 0.0), "point")
bad("relative_rows-points-None", lambda: geometry.relative_rows(4, None, None, [0, 1]), "point_i")
for label, x in [("str", "x"), ("zero", [0.0, 0.0]), ("nan", [nan, 1.0]), ("3d", [1.0, 0, 0]),
                 ("None", None), ("bool", [True, False])]:
    bad(f"relative_rows-normal-{label}",
        lambda x=x: geometry.relative_rows(4, (0, 1), (2, 3), x), "normal")
for label, x in [("str", "t"), ("not-unit", [2.0, 0.0]), ("parallel", [0.0, 1.0]),
                 ("nan", [nan, 0.0])]:
    bad(f"relative_rows-tangent-{label}",
        lambda x=x: geometry.relative_rows(4, (0, 1), (2, 3), [0.0, 1.0], tangent=x), "tangent")
for label, x in NOT_A_NUMBER[:6] + NOT_FINITE:
    bad(f"plane_rows-phi-{label}", lambda x=x: geometry.plane_rows(3, (0, 1), x), "phi")
for label, x in [("float", 1.5), ("str", "2"), ("True", True), ("range", 9), ("point-dof", 0)]:
    bad(f"plane_rows-link-{label}", lambda x=x: geometry.plane_rows(3, (0, 1), 0.0, link=x),
        "link")

# ---- fe -------------------------------------------------------------------------------------------
POSITIVE_BAD = [("zero", 0.0), ("negative", -1.0), ("nan", nan), ("inf", inf), ("str", "1"),
                ("True", True), ("None", None), ("list", [1.0])]
for name in ("length", "EA", "rhoA"):
    for label, x in POSITIVE_BAD:
        args = dict(length=1.0, EA=1.0, rhoA=1.0)
        args[name] = x
        bad(f"bar_element-{name}-{label}", lambda a=args: fe.bar_element(**a), name)
for label, x in POSITIVE_BAD[:5]:
    bad(f"frame_element-EI-{label}", lambda x=x: fe.frame_element(1.0, 1.0, x, 1.0), "EI")
    bad(f"paper_bar_properties-m-{label}", lambda x=x: fe.paper_bar_properties(m=x), "m")
    bad(f"bar_model-length-{label}", lambda x=x: fe.bar_model(2, length=x), "length")
K2, M2 = fe.bar_element(1.0, 1.0, 1.0)
for label, x in [("str", "4"), ("zero", 0), ("float", 2.5), ("float-integral", 2.0),
                 ("True", True), ("None", None)]:
    bad(f"assemble_chain-n_elements-{label}", lambda x=x: fe.assemble_chain(K2, M2, x),
        "n_elements")
    bad(f"bar_model-n_elements-{label}", lambda x=x: fe.bar_model(x), "n_elements")
    bad(f"frame_model-n_elements-{label}", lambda x=x: fe.frame_model(x, 1.0, 1.0, 1.0, 1.0),
        "n_elements")
for label, x in [("str", "x"), ("odd", np.eye(3)), ("ragged", [[1.0, 2.0], [3.0]]),
                 ("nan", [[nan, 0.0], [0.0, 1.0]])]:
    bad(f"assemble_chain-k_e-{label}", lambda x=x: fe.assemble_chain(x, M2, 2), "k_e")
for label, x in [("str", "yes"), ("int", 1), ("None", None)]:
    bad(f"bar_model-clamped_left-{label}", lambda x=x: fe.bar_model(2, clamped_left=x),
        "clamped_left")
    bad(f"frame_model-clamped_left-{label}",
        lambda x=x: fe.frame_model(2, 1.0, 1.0, 1.0, 1.0, clamped_left=x), "clamped_left")
KB, MB = fe.bar_model(2)
for label, x in [("float", [0.5]), ("str", "0"), ("str-list", ["0"]), ("None", None),
                 ("range", [9]), ("negative", [-1]), ("bool", [True])]:
    bad(f"clamp-dofs-{label}", lambda x=x: fe.clamp(KB, MB, x), "dofs")
bad("clamp-K-shape", lambda: fe.clamp(np.eye(2), MB, [0]), "K")
for label, x in [("negative", -0.1), ("nan", nan), ("str", "0.1"), ("True", True),
                 ("None", None)]:
    bad(f"mass_damping-mu_over_m-{label}", lambda x=x: fe.mass_damping(MB, x), "mu_over_m")
    bad(f"stiffness_damping-c-{label}", lambda x=x: fe.stiffness_damping(KB, x), "c")
bad("mass_damping-M-str", lambda: fe.mass_damping("M", 0.1), "M")
for label, x in [("str", "ab"), ("one", (1.0,)), ("zero-omega", (0.0, 0.1)),
                 ("negative-omega", (-1.0, 0.1)), ("nan-omega", (nan, 0.1)),
                 ("negative-zeta", (1.0, -0.1)), ("nan-zeta", (1.0, nan)),
                 ("str-zeta", (1.0, "0.1")), ("bool-omega", (True, 0.1)), ("None", None),
                 ("same-frequency", (10.0, 0.1))]:
    bad(f"rayleigh_coefficients-mode1-{label}",
        lambda x=x: fe.rayleigh_coefficients(x, (10.0, 0.05)), "mode1")
bad("rayleigh_damping-K-shape", lambda: fe.rayleigh_damping(MB, np.eye(2), (1, 0.1), (2, 0.1)),
    "K")
for label, x in [("zero", 0), ("too-many", 99), ("float", 2.5), ("str", "2"), ("True", True)]:
    bad(f"natural_modes-count-{label}", lambda x=x: fe.natural_modes(MB, KB, x), "count")
    bad(f"natural_frequencies-count-{label}", lambda x=x: fe.natural_frequencies(MB, KB, x),
        "count")
bad("natural_modes-M-not-pd", lambda: fe.natural_modes(-MB, KB), "M")
bad("natural_modes-M-str", lambda: fe.natural_modes("M", KB), "M")
bad("modal_damping_ratios-C-shape", lambda: fe.modal_damping_ratios(MB, KB, np.eye(2)), "C")
bad("modal_damping_ratios-C-str", lambda: fe.modal_damping_ratios(MB, KB, "C"), "C")


# ---- inputs that look odd but are accepted, with the reason ------------------------------------

ACCEPTED = [
    ("contacts-single-Contact", lambda: run(contacts=WALL),
     "one pair need not be wrapped in a list"),
    ("contacts-tuple", lambda: run(contacts=(WALL,)), "any sequence of pairs"),
    ("contacts-empty", lambda: run(contacts=[]), "a structure without contacts"),
    ("u0-scalar", lambda: run(u0=0.0), "a number is used for every DOF (documented)"),
    ("u0-column", lambda: run(u0=[[0.0]]), "an (n, 1) or (1, n) array is flattened"),
    ("u0-int-list", lambda: run(u0=[0]), "integers are numbers"),
    ("dt-int", lambda: run(dt=1, t_end=2), "an int is a number"),
    ("dt-numpy", lambda: run(dt=np.float64(0.01)), "numpy scalars are numbers"),
    ("dt-0d-array", lambda: run(dt=np.array(0.01)), "a 0-d real array is a number"),
    ("t_end-zero", lambda: run(t_end=0.0), "returns the initial state only"),
    ("t_end-not-a-multiple", lambda: run(t_end=0.105), "the last step overshoots t_end"),
    ("penetration_tolerance-zero", lambda: run(penetration_tolerance=0.0), "exact start"),
    ("energy_tolerance-zero", lambda: run(energy_tolerance=0.0),
     "warn at any growth beyond the comparison windows"),
    ("stop_at_rest-zero", lambda: run(stop_at_rest=0.0), "stop as soon as at rest"),
    ("max_iterations-numpy-int", lambda: run(max_iterations=np.int64(5)), "numpy integers"),
    ("beta-unconditional", lambda: run(beta0=1.0, beta1=0.6), "damped GN22"),
    ("normal_stiffness-per-pair", lambda: run("arctan", normal_stiffness=[0.0]),
     "one value per pair (documented)"),
    ("Model-sparse", lambda: vc.Model(sp.eye(2, format="csr"), sp.eye(2, format="csr")),
     "scipy.sparse matrices are accepted (kept sparse)"),
    ("Model-int-matrices", lambda: vc.Model([[1]], [[2]]), "integers are numbers"),
    ("Model-K-indefinite", lambda: vc.Model([[1.0]], [[-1.0]]),
     "negative stiffness models an unstable equilibrium (buckling, a magnet's pull)"),
    ("Model-C-indefinite", lambda: vc.Model([[1.0]], [[1.0]], C=[[-0.1]]),
     "negative damping models self-excitation (the energy check warns for passive runs)"),
    ("Model-load-callable", lambda: vc.Model([[1.0]], [[1.0]], load=lambda t: [t]),
     "checked on every grid time by integrate"),
    ("Contact-int-row", lambda: vc.Contact(normal=[1], gap=0), "integers are numbers"),
    ("Contact-large-friction", lambda: contact(friction=5.0), "k_f > 1 exists (rubber)"),
    ("Contact-row-lever-arm", lambda: run(contacts=[vc.Contact(normal=[1e-3], gap=1.0)]),
     "a row of 1e-3 (a lever arm in m) is well inside the accepted 1e-8..1e8"),
    ("Contact-normal_force-callable", lambda: floor(normal_force=lambda t: 1),
     "checked on the grid by integrate"),
    ("Contact-normal_force-zero", lambda: floor(normal_force=0.0), "an unloaded pair"),
    ("Contact-friction_curve-list", lambda: contact(friction_curve=[0.5, 0.5, 1.0]),
     "any sequence of three numbers"),
    ("relative_rows-numpy-int", lambda: geometry.relative_rows(np.int64(4), (np.int64(0), 1),
                                                               None, [0.0, 2.0]),
     "numpy integers; the normal is normalised"),
    ("clamp-empty", lambda: fe.clamp(KB, MB, []), "nothing clamped"),
    ("clamp-scalar", lambda: fe.clamp(KB, MB, 0), "one DOF"),
    ("rayleigh-zero-ratio", lambda: fe.rayleigh_coefficients((1.0, 0.0), (2.0, 0.1)),
     "an undamped mode"),
    ("mass_damping-zero", lambda: fe.mass_damping(MB, 0), "no damping"),
]


@pytest.mark.parametrize("call, name", [(c, n) for _, c, n in BAD], ids=[i for i, _, _ in BAD])
def test_bad_input_is_refused_with_its_name(call, name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises((TypeError, ValueError)) as info:
            call()
    assert name in str(info.value), f"{type(info.value).__name__}: {info.value}"


@pytest.mark.parametrize("call", [c for _, c, _ in ACCEPTED], ids=[i for i, _, _ in ACCEPTED])
def test_documented_odd_inputs_are_accepted(call):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        call()


def test_the_fuzz_is_large_and_its_cases_distinct():
    ids = [i for i, _, _ in BAD]
    assert len(ids) >= 150 and len(set(ids)) == len(ids)
    assert len({i for i, _, _ in ACCEPTED}) == len(ACCEPTED)


# ---- drawn junk for the scalar arguments of integrate --------------------------------------------

JUNK = st.one_of(
    st.text(max_size=5), st.text(alphabet="0123456789.e-", min_size=1, max_size=6),
    st.booleans(), st.none(), st.lists(st.floats(), min_size=1, max_size=2),
    st.dictionaries(st.text(max_size=2), st.integers(), max_size=1), st.complex_numbers(),
    st.sampled_from([nan, inf, -inf]), st.binary(max_size=3))

SCALARS = {  # argument -> (strategy of bad values of the right type, how to pass it)
    "dt": st.floats(max_value=0.0, allow_nan=False),
    "t_end": st.floats(max_value=-1e-300, allow_nan=False),
    "penetration_tolerance": st.floats(max_value=-1e-300, allow_nan=False),
    "beta0": st.floats(max_value=-1e-300, allow_nan=False),
    "beta1": st.floats(max_value=0.4999, allow_nan=False),
    "max_iterations": st.one_of(st.integers(max_value=0), st.floats(allow_nan=False)),
    "energy_tolerance": st.floats(max_value=-1e-300, allow_nan=False),
    "rest_velocity": st.floats(max_value=0.0, allow_nan=False),
}


@given(name=st.sampled_from(sorted(SCALARS)), data=st.data())
def test_drawn_junk_scalars_are_refused_with_their_name(name, data):
    value = data.draw(st.one_of(JUNK, SCALARS[name]), label=name)
    assume(not (value is None and name == "rest_velocity"))  # None: the documented default
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises((TypeError, ValueError)) as info:
            run(**{name: value})
    assert name in str(info.value), f"{value!r}: {info.value}"
