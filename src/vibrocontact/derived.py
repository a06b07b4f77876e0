"""Symbolic derivations of the GN22 scheme and of the constrained step (paper's eqs. 7-12).

Each function builds its result with sympy (imported inside, so ``import vibrocontact``
does not need sympy) and either returns sympy objects, for display in the book, or
``lambdify``-s them into numpy functions, so that the book, the tests and the solver can be
compared with the same formulas.

Conventions (those of :mod:`vibrocontact.newmark` and the paper's table): step ``dt``,
``beta0 = 2 beta`` and ``beta1 = gamma`` of classical Newmark, ``Omega = omega dt``.
Constraint forces enter the equation of motion as ``+ P_N^T lambda0`` on the left (7), so
``lambda0 >= 0`` pushes the pair apart (towards ``P_N U < d0``); jumps as
``M dU + Pbar^T lambda_l = 0`` (8).
"""
from __future__ import annotations


def gn22_scheme(m: int = 2):
    """Predictors and coefficients of GNpj with ``p = m`` (paper's table, row 1).

    Returns a dict of sympy objects: ``dt``, ``beta`` (``beta_0 .. beta_m``, with
    ``beta_m = 1``), ``U`` (``U^(0) .. U^(m)`` at ``t``), and the lists ``q``, ``b``,
    ``b_star``, ``q_star``::

        q_l = sum_{j=l..m} U^(j) dt^(j-l)/(j-l)!,   b_l = beta_l dt^(m-l)/(m-l)!,
        b_l* = b_l / b_0,                             q_l* = q_l - b_l* q_0

    so that ``U^(l)(t+dt) = q_l + b_l Delta`` with ``Delta = U^(m)(t+dt) - U^(m)(t)``,
    or, eliminating ``Delta``, ``U^(l)(t+dt) = q_l* + b_l* U(t+dt)``.
    """
    import sympy as sp

    dt = sp.Symbol("Delta_t", positive=True)
    beta = list(sp.symbols(f"beta0:{m}", positive=True)) + [sp.Integer(1)]
    U = sp.symbols(f"U0:{m + 1}")
    q = [sum(U[j] * dt ** (j - l) / sp.factorial(j - l) for j in range(l, m + 1))
         for l in range(m + 1)]
    b = [beta[l] * dt ** (m - l) / sp.factorial(m - l) for l in range(m + 1)]
    b_star = [sp.simplify(bl / b[0]) for bl in b]
    q_star = [sp.expand(q[l] - b_star[l] * q[0]) for l in range(m + 1)]
    return {"dt": dt, "beta": beta, "U": U, "q": q, "b": b, "b_star": b_star, "q_star": q_star}


def gn22_amplification():
    """Amplification matrix of GN22 on ``x'' + 2 zeta omega x' + omega^2 x = 0``.

    Derived from :func:`gn22_scheme`: write the step with the unknown acceleration
    increment, impose the equation of motion at ``t`` and at ``t + dt``, and read off the
    linear map ``(x_n, dt v_n) -> (x_{n+1}, dt v_{n+1})``. Returns
    ``(matrix, (Omega, beta0, beta1, zeta))`` with ``Omega = omega dt``.
    """
    import sympy as sp

    scheme = gn22_scheme(2)
    dt, (beta0, beta1, _), (u, v, a) = scheme["dt"], scheme["beta"], scheme["U"]
    Omega, zeta = sp.symbols("Omega zeta", nonnegative=True)
    omega = Omega / dt
    delta = sp.Symbol("Delta")
    new = [ql + bl * delta for ql, bl in zip(scheme["q"], scheme["b"])]
    # equation of motion at t fixes a; at t + dt it fixes the increment Delta
    a_n = -2 * zeta * omega * v - omega**2 * u
    new = [expr.subs(a, a_n) for expr in new]
    (delta_n,) = sp.solve(new[2] + 2 * zeta * omega * new[1] + omega**2 * new[0], delta)
    x, y = sp.symbols("x y")  # state (x, dt v)
    state_map = [new[0].subs(delta, delta_n), dt * new[1].subs(delta, delta_n)]
    state_map = [sp.expand(e.subs(v, y / dt).subs(u, x)) for e in state_map]
    matrix = sp.Matrix([[sp.simplify(sp.diff(e, s)) for s in (x, y)] for e in state_map])
    return matrix, (Omega, beta0, beta1, zeta)


def gn22_damper_travel():
    """One GN22 step of a DOF held by its damping alone, ``x'' + r x' = 0``, from ``x = 0`` and a
    consistent start ``a = -r v``: the displacement over ``dt v`` (the reach of the velocity).

    Derived from :func:`gn22_scheme` as :func:`gn22_amplification` is. Returns
    ``(travel, (R, beta0, beta1))`` with ``R = r dt`` (the decay of the mode in one step).
    """
    import sympy as sp

    scheme = gn22_scheme(2)
    dt, (beta0, beta1, _), (u, v, a) = scheme["dt"], scheme["beta"], scheme["U"]
    R = sp.Symbol("R", nonnegative=True)
    r = R / dt
    delta = sp.Symbol("Delta")
    new = [(ql + bl * delta).subs({a: -r * v, u: 0}) for ql, bl in zip(scheme["q"], scheme["b"])]
    (delta_n,) = sp.solve(new[2] + r * new[1], delta)
    travel = sp.simplify(new[0].subs(delta, delta_n) / (dt * v))
    return travel, (R, beta0, beta1)


def gn22_characteristic_polynomial():
    """Characteristic polynomial ``det(A - lambda I)`` of :func:`gn22_amplification`.

    Returns ``(numerator, denominator, lam, symbols)``: the polynomial is
    ``numerator/denominator`` in ``lam``; the denominator ``2 + beta0 Omega^2 +
    4 beta1 zeta Omega`` is positive, so the roots are those of the numerator.
    """
    import sympy as sp

    matrix, symbols = gn22_amplification()
    lam = sp.Symbol("lambda")
    numerator, denominator = sp.fraction(sp.factor(sp.together((matrix - lam * sp.eye(2)).det())))
    return sp.expand(numerator), sp.expand(denominator), lam, symbols


def gn22_bilinear_coefficients(zeta_zero: bool = True):
    """Coefficients ``[c2, c1, c0]`` of the characteristic polynomial after ``lambda = (1+z)/(1-z)``.

    The map sends ``|lambda| < 1`` to ``Re z < 0``; a real quadratic has both roots in the
    closed left half-plane iff its three coefficients have one sign (Routh-Hurwitz for
    degree 2). With ``zeta = 0``: ``c2 = 4 (2 + (beta0 - beta1) Omega^2)``,
    ``c1 = 2 (2 beta1 - 1) Omega^2``, ``c0 = 2 Omega^2`` (sympy gives them; this
    docstring is a reading aid).
    """
    import sympy as sp

    numerator, _, lam, symbols = gn22_characteristic_polynomial()
    Omega, beta0, beta1, zeta = symbols
    if zeta_zero:
        numerator = numerator.subs(zeta, 0)
    z = sp.Symbol("z")
    mapped = sp.expand(sp.cancel(numerator.subs(lam, (1 + z) / (1 - z)) * (1 - z) ** 2))
    return [sp.factor(c) for c in sp.Poly(mapped, z).all_coeffs()], z, symbols


def gn22_amplification_function():
    """``lambdify`` of :func:`gn22_amplification`: ``f(Omega, beta0, beta1, zeta) -> 2x2 array``."""
    import numpy as np
    import sympy as sp

    matrix, symbols = gn22_amplification()
    raw = sp.lambdify(symbols, matrix, "numpy")

    def amplification(omega_dt, beta0, beta1, zeta=0.0):
        return np.asarray(raw(omega_dt, beta0, beta1, zeta), dtype=float)

    amplification.__doc__ = "GN22 amplification matrix for the state (x, dt v), from sympy."
    return amplification


# ----------------------------------------------------------- the constrained step (12)


def _step_matrix_symbols():
    import sympy as sp

    n, c = sp.symbols("n c", integer=True, positive=True)
    M, C, K = (sp.MatrixSymbol(name, n, n) for name in ("M", "C", "K"))
    R, u, v, a = (sp.MatrixSymbol(name, n, 1) for name in ("R", "u", "v", "a"))
    P_N = sp.MatrixSymbol("P_N", c, n)
    d0 = sp.MatrixSymbol("d_0", c, 1)
    dt, beta0, beta1 = sp.symbols("Delta_t beta0 beta1", positive=True)
    return n, c, (M, C, K, R, P_N, d0, u, v, a, dt, beta0, beta1)


def constrained_step_expressions():
    """The constrained GN22 step (12) as sympy matrix expressions (closed pairs, no slip).

    From the table: ``b_l* = b_l/b_0``, ``q_l* = q_l - b_l* q_0``; with ``U = U(t+dt)``
    the equation of motion (7) at ``t + dt`` becomes the KKT system::

        A U + P_N^T lambda0 = G,    P_N U = d0,
        A = b2* M + b1* C + K,      G = R - (M q2* + C q1*)

    Eliminating ``U = A^-1 (G - P_N^T lambda0)`` (Schur complement on the multipliers)::

        lambda0 = (P_N A^-1 P_N^T)^-1 (P_N A^-1 G - d0)

    then the Newmark velocity ``U'- = q1* + b1* U`` and the velocity jump (8) with
    ``Pbar = P_N``: ``M dU' + P_N^T lambda1 = 0``, ``P_N (U'- + dU') = 0``, so
    ``lambda1 = (P_N M^-1 P_N^T)^-1 P_N U'-`` (an impulse, N s). Returns a dict of
    expressions (keys ``A, G, U, lambda0, v_minus, lambda1, v_plus``) and the tuple of
    input symbols ``(M, C, K, R, P_N, d0, u, v, a, dt, beta0, beta1)``.
    """
    import sympy as sp

    _, _, inputs = _step_matrix_symbols()
    M, C, K, R, P_N, d0, u, v, a, dt, beta0, beta1 = inputs
    scheme = gn22_scheme(2)
    sub = {scheme["dt"]: dt, scheme["beta"][0]: beta0, scheme["beta"][1]: beta1}
    b1s, b2s = (scheme["b_star"][l].subs(sub) for l in (1, 2))
    # q_l* with the scalar symbols U0, U1, U2 replaced by the vectors u, v, a
    q_star = []
    for l in (1, 2):
        expr = sp.expand(scheme["q_star"][l].subs(sub))
        coeffs = [expr.coeff(s) for s in scheme["U"]]
        q_star.append(coeffs[0] * u + coeffs[1] * v + coeffs[2] * a)
    q1s, q2s = q_star
    A = b2s * M + b1s * C + K
    G = R - (M * q2s + C * q1s)
    Ainv = A.I
    lambda0 = (P_N * Ainv * P_N.T).I * (P_N * Ainv * G - d0)
    U = Ainv * (G - P_N.T * lambda0)
    v_minus = q1s + b1s * U
    lambda1 = (P_N * M.I * P_N.T).I * P_N * v_minus
    v_plus = v_minus - M.I * P_N.T * lambda1
    exprs = {"A": A, "G": G, "U": U, "lambda0": lambda0, "v_minus": v_minus,
             "lambda1": lambda1, "v_plus": v_plus}
    return exprs, inputs


def constrained_step_function():
    """Numeric one-step function lambdified from :func:`constrained_step_expressions`.

    Returns ``step(M, C, K, R, P_N, d0, u, v, a, dt, beta0, beta1) -> (U, lambda0, lambda1)``
    for numpy arrays: ``M, C, K`` (n, n); ``R, u, v, a`` (n,) the load at ``t + dt`` and
    the state at ``t``; ``P_N`` (c, n) the rows of the pairs taken as closed; ``d0`` (c,).
    ``U`` (n,) is the displacement at ``t + dt`` with ``P_N U = d0``; ``lambda0`` (c,) the
    position multipliers (forces, N; positive = compressive, enters as ``+P_N^T lambda0``);
    ``lambda1`` (c,) the impulses (N s) that remove the normal velocity ``P_N U'-``.
    No active-set logic: every row is enforced, whatever the sign of its multiplier.
    """
    import numpy as np
    import sympy as sp

    exprs, inputs = constrained_step_expressions()
    raw = sp.lambdify(inputs, (exprs["U"], exprs["lambda0"], exprs["lambda1"]), "numpy")

    def step(M, C, K, R, P_N, d0, u, v, a, dt, beta0, beta1):
        column = lambda x: np.asarray(x, dtype=float).reshape(-1, 1)  # noqa: E731
        P = np.atleast_2d(np.asarray(P_N, dtype=float))
        U, lambda0, lambda1 = raw(np.asarray(M, float), np.asarray(C, float),
                                  np.asarray(K, float), column(R), P, column(d0),
                                  column(u), column(v), column(a), float(dt),
                                  float(beta0), float(beta1))
        return (np.asarray(U).ravel(), np.asarray(lambda0).ravel(),
                np.asarray(lambda1).ravel())

    step.__doc__ = constrained_step_function.__doc__
    return step


def sliding_jump_expressions():
    """Velocity jump (10)-(11) with one pair sliding, as sympy matrix expressions.

    The sliding pair's force direction is ``W = P_N + k_f s P_T`` (``s = sign(mu)``), its
    constraint row stays ``P_N``. With ``Pbar = W`` (force rows) and ``Pbarbar = P_N``
    (constraint rows): ``M dU + W^T lambda = 0``, ``P_N (U- + dU) = 0``, so::

        lambda = (P_N M^-1 W^T)^-1 P_N U-,   dU = -M^-1 W^T lambda,   mu = k_f s lambda

    Returns ``(exprs, inputs)`` with ``exprs`` keys ``delassus, lambda, mu, U_plus`` and
    inputs ``(M, P_N, P_T, k_f, s, U_minus)``. The Delassus operator ``P_N M^-1 W^T`` is
    not symmetric once more than one row is present (see :func:`sliding_delassus`).
    """
    import sympy as sp

    n, c = sp.symbols("n c", integer=True, positive=True)
    M = sp.MatrixSymbol("M", n, n)
    P_N, P_T = sp.MatrixSymbol("P_N", c, n), sp.MatrixSymbol("P_T", c, n)
    U_minus = sp.MatrixSymbol("U_minus", n, 1)
    k_f, s = sp.symbols("k_f s", real=True)
    W = P_N + k_f * s * P_T
    delassus = P_N * M.I * W.T
    lam = delassus.I * P_N * U_minus
    exprs = {"delassus": delassus, "lambda": lam, "mu": k_f * s * lam,
             "U_plus": U_minus - M.I * W.T * lam}
    return exprs, (M, P_N, P_T, k_f, s, U_minus)


def sliding_jump_function():
    """``jump(M, P_N, P_T, k_f, s, U_minus) -> (lambda, mu, U_plus)`` lambdified from (10)-(11).

    ``P_N``, ``P_T`` (c, n): normal and tangential rows of sliding pairs, ``s`` the sign of
    the tangential multiplier (the direction friction acts in, from the stick solution),
    ``U_minus`` (n,) the velocity (or acceleration) before the jump. ``lambda`` (c,) normal,
    ``mu = k_f s lambda`` tangential multipliers (``|mu| = k_f lambda``, eq. 9);
    ``U_plus`` satisfies ``P_N U_plus = 0``.
    """
    import numpy as np
    import sympy as sp

    exprs, inputs = sliding_jump_expressions()
    raw = sp.lambdify(inputs, (exprs["lambda"], exprs["mu"], exprs["U_plus"]), "numpy")

    def jump(M, P_N, P_T, k_f, s, U_minus):
        lam, mu, plus = raw(np.asarray(M, float), np.atleast_2d(np.asarray(P_N, float)),
                            np.atleast_2d(np.asarray(P_T, float)), float(k_f), float(s),
                            np.asarray(U_minus, float).reshape(-1, 1))
        return np.asarray(lam).ravel(), np.asarray(mu).ravel(), np.asarray(plus).ravel()

    jump.__doc__ = sliding_jump_function.__doc__
    return jump


def rigid_bar_on_two_supports():
    """Contact rows of a planar rigid bar on two point supports (3 DOF), in sympy.

    DOFs ``(u, v, theta)`` of the centre (horizontal, vertical, rotation), mass ``m``,
    moment of inertia ``J``, supports at ``x = -l/2`` and ``x = +l/2`` on a horizontal
    plane below the bar. A support point moves by ``(u - y_p theta, v + x_p theta)``
    (small rotation, ``y_p = 0`` here); the normal ``n = (0, -1)`` points into the plane,
    the tangent ``tau = (1, 0)``, and the rows are the gradients (1) of ``n . r`` and
    ``tau . r``. Returns ``(M, P_N, P_T, symbols)`` with ``P_N``, ``P_T`` of shape (2, 3).
    """
    import sympy as sp

    m, J, l = sp.symbols("m J l", positive=True)
    u, v, theta = sp.symbols("u v theta")
    dofs = sp.Matrix([u, v, theta])
    normal, tangent = sp.Matrix([0, -1]), sp.Matrix([1, 0])
    rows_n, rows_t = [], []
    for x_p in (-l / 2, l / 2):
        point = sp.Matrix([u, v + x_p * theta])
        rows_n.append((normal.T * point).jacobian(dofs))
        rows_t.append((tangent.T * point).jacobian(dofs))
    M = sp.diag(m, m, J)
    return M, sp.Matrix.vstack(*rows_n), sp.Matrix.vstack(*rows_t), (m, J, l)


def sliding_delassus(M, P_N, P_T, k_f, sliding):
    """Delassus matrix ``Pbarbar M^-1 Pbar^T`` of (11) for given rows (sympy or numpy).

    ``sliding`` is a sequence of ``(pair index, sign of mu)``. Constraint rows
    ``Pbarbar = [P_N; P_T of sticking pairs]``; force rows ``Pbar`` equal to them except
    that a sliding pair's normal row becomes ``P_Nj + k_f s_j P_Tj``. Works on sympy
    matrices (symbolic) and returns a sympy matrix.
    """
    import sympy as sp

    M, P_N, P_T = sp.Matrix(M), sp.Matrix(P_N), sp.Matrix(P_T)
    slide = dict(sliding)
    force_normal = sp.Matrix.vstack(*[
        P_N[j, :] + (k_f * slide[j] * P_T[j, :] if j in slide else sp.zeros(1, P_N.cols))
        for j in range(P_N.rows)])
    stick = [j for j in range(P_T.rows) if j not in slide]
    constraint_rows = sp.Matrix.vstack(P_N, *[P_T[j, :] for j in stick])
    force_rows = sp.Matrix.vstack(force_normal, *[P_T[j, :] for j in stick])
    return sp.simplify(constraint_rows * M.inv() * force_rows.T)


def normal_impulse_of_step(normal_force_start, lambda0, lambda1, dt, beta1):
    """Total normal impulse a closed pair transmits over one GN22 step (N s), per pair.

    From the Newmark velocity update ``U'- = U' + dt [(1 - beta1) U''(t) + beta1 U''-]``
    (the constraint force in ``U''(t)`` is ``F_N(t)``, in ``U''-`` it is ``lambda0``) and the
    velocity jump ``lambda1``::

        S_N = dt [(1 - beta1) F_N(t) + beta1 lambda0] + lambda1

    ``normal_force_start`` is ``F_N(t)``, the force at the start of the step (``lambda0 +
    lambda2`` of the previous step, 0 for a pair that was open). With ``beta1 = 1/2`` this is
    ``(F_N(t) + lambda0) dt/2 + lambda1``, one reading of the damaged line in step 3 of the
    paper's algorithm; see the GN22 chapter for why ``F_N(t + dt)`` in place of ``lambda0``
    gives the wrong sign at an impact. Positive = compressive.
    """
    import numpy as np

    return (dt * ((1.0 - beta1) * np.asarray(normal_force_start, dtype=float)
                  + beta1 * np.asarray(lambda0, dtype=float)) + np.asarray(lambda1, dtype=float))


def package_matches_scheme(dt=0.02, beta0=0.6, beta1=0.55, u=0.1, v=-2.0, a=30.0):
    """The sympy GN22 predictors and coefficients against :mod:`vibrocontact.newmark`.

    Evaluates :func:`gn22_scheme` at one set of numbers and returns
    ``{name: (sympy values, package values)}`` for ``"q"`` (predictors), ``"b"``
    (coefficients) and ``"b*, q*"`` (the normalised ``b1*, b2*, q1*, q2*``).
    """
    import numpy as np
    import sympy as sp

    from . import newmark

    scheme = gn22_scheme(2)
    (b0, b1, _), (U0, U1, U2) = scheme["beta"], scheme["U"]
    numbers = {scheme["dt"]: dt, b0: beta0, b1: beta1, U0: u, U1: v, U2: a}

    def value(e):
        return float(sp.sympify(e).subs(numbers))

    (b1s, b2s), (q1s, q2s) = newmark.normalised(dt, beta0, beta1, u, v, a)
    return {
        "q": (np.array([value(e) for e in scheme["q"]]),
              np.asarray(newmark.predictors(u, v, a, dt), float)),
        "b": (np.array([value(e) for e in scheme["b"]]),
              np.asarray(newmark.coefficients(dt, beta0, beta1), float)),
        "b*, q*": (np.array([value(e) for e in scheme["b_star"][1:] + scheme["q_star"][1:]]),
                   np.array([b1s, b2s, q1s, q2s], float)),
    }


def wall_impact_step(dt=0.05, gap=0.01, speed=0.5, beta0=0.5, beta1=0.5):
    """One constrained GN22 step of a 3-mass chain whose free end reaches a wall.

    The chain (unit masses, springs ``[2 -1 0; -1 2 -1; 0 -1 1]``, damping ``0.02 K``, fixed at
    the left) starts at rest except the free end, moving at ``speed`` towards a wall ``gap``
    away; :func:`constrained_step_function` takes one step of ``dt`` with the wall's row
    enforced. Returns a dict: ``U``, ``lambda0`` [force], ``lambda1`` [impulse]; ``kkt_error``
    (largest difference from a direct solve of the KKT system (the paper's eq. 12)),
    ``momentum_error`` (of the momentum balance with the impulse of
    :func:`normal_impulse_of_step`); ``impulse`` (that ``S_N``), ``arrival_momentum``
    (``m v`` of the free end) and ``end_force_reading`` (``(F_N(t) + F_N(t+dt)) dt/2 +
    lambda1`` with ``F_N(t+dt) = lambda0 + lambda2``, the other reading of the scan).
    """
    import numpy as np

    from . import newmark

    step = constrained_step_function()
    M = np.eye(3)
    K = np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])
    C = 0.02 * K
    wall = np.array([[0.0, 0.0, 1.0]])
    gaps = np.array([gap])
    u, v = np.zeros(3), np.array([0.0, 0.0, speed])
    a = np.linalg.solve(M, -(C @ v + K @ u))           # consistent at t, pair open
    U, lambda0, lambda1 = step(M, C, K, np.zeros(3), wall, gaps, u, v, a, dt, beta0, beta1)
    (b1s, b2s), (q1s, q2s) = newmark.normalised(dt, beta0, beta1, u, v, a)
    A = b2s * M + b1s * C + K
    G = -(M @ q2s + C @ q1s)
    kkt = np.linalg.solve(np.block([[A, wall.T], [wall, np.zeros((1, 1))]]), np.r_[G, gaps])
    v_minus = q1s + b1s * U
    v_plus = v_minus - np.linalg.solve(M, wall.T @ lambda1)
    start_force = np.zeros(1)                           # open at t: F_N(t) = 0
    impulse = normal_impulse_of_step(start_force, lambda0, lambda1, dt, beta1)

    def elastic(uu, vv):
        return -(C @ vv + K @ uu)

    balance = M @ (v_plus - v) - dt * ((1 - beta1) * elastic(u, v) + beta1 * elastic(U, v_minus))
    a_minus = q2s + b2s * U
    lambda2 = np.linalg.solve(wall @ np.linalg.solve(M, wall.T), wall @ a_minus)
    end_reading = (start_force + lambda0 + lambda2) / 2 * dt + lambda1
    return dict(U=U, lambda0=float(lambda0[0]), lambda1=float(lambda1[0]),
                kkt_error=float(np.abs(np.r_[U, lambda0] - kkt).max()),
                wall_error=float(abs(wall @ U - gaps)[0]),
                momentum_error=float(np.abs(balance + wall.T @ impulse).max()),
                impulse=float(impulse[0]), arrival_momentum=float(M[2, 2] * v[2]),
                end_force_reading=float(end_reading[0]))
