"""Finite elements against exact modes of rods and beams."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from vibrocontact import fe


def test_bar_element_is_symmetric_conserves_mass_and_has_one_rigid_mode():
    k, m = fe.bar_element(0.3, EA=2.0, rhoA=5.0)
    assert np.allclose(k, k.T) and np.allclose(m, m.T)
    # a rigid translation carries the element's whole mass and no strain
    ones = np.ones(2)
    assert ones @ m @ ones == pytest.approx(5.0 * 0.3)
    assert np.allclose(k @ ones, 0.0)


def test_frame_element_rigid_motions_are_strain_free_and_carry_the_mass():
    L, rhoA = 0.7, 3.0
    k, m = fe.frame_element(L, EA=10.0, EI=2.0, rhoA=rhoA)
    translate_x = np.array([1, 0, 0, 1, 0, 0.0])
    translate_y = np.array([0, 1, 0, 0, 1, 0.0])
    rotate = np.array([0, 0, 1, 0, L, 1.0])  # small rotation about node 1: v2 = L theta
    for rigid in (translate_x, translate_y, rotate):
        assert np.allclose(k @ rigid, 0.0, atol=1e-12)
    assert translate_x @ m @ translate_x == pytest.approx(rhoA * L)
    assert translate_y @ m @ translate_y == pytest.approx(rhoA * L)
    assert np.all(np.linalg.eigvalsh(m) > 0)


def test_assembly_is_banded_and_sums_mass():
    k_e, m_e = fe.frame_element(0.25, 1.0, 1.0, 2.0)
    K, M = fe.assemble_chain(k_e, m_e, 4)
    assert K.shape == (15, 15)
    i, j = np.nonzero(K)
    assert np.max(np.abs(i - j)) <= 5  # bandwidth 2*3 - 1
    ux = np.zeros(15)
    ux[0::3] = 1.0
    assert ux @ M @ ux == pytest.approx(2.0 * 1.0)


def test_clamp_removes_rows_and_columns():
    M, K = fe.bar_model(3)
    Kc, Mc, kept = fe.clamp(K, M, [0, 3])
    assert kept.tolist() == [1, 2]
    assert np.array_equal(Kc, K[1:3, 1:3]) and np.array_equal(Mc, M[1:3, 1:3])
    with pytest.raises(ValueError):
        fe.clamp(K, M, [4])


def free_free_bar_error(n_elements, mode=1, length=2.0, EA=3.0, rhoA=0.5):
    M, K = fe.bar_model(n_elements, length, EA, rhoA)
    omega = fe.natural_frequencies(M, K, mode + 1)
    exact = mode * math.pi * math.sqrt(EA / rhoA) / length
    return omega, (omega[mode] - exact) / exact


def test_free_free_bar_rigid_mode_and_exact_frequencies():
    omega, _ = free_free_bar_error(40, mode=3)
    assert omega[0] < 1e-6 * omega[1]  # rigid translation
    c, L = math.sqrt(3.0 / 0.5), 2.0
    exact = np.arange(1, 4) * math.pi * c / L
    assert np.allclose(omega[1:], exact, rtol=3e-3)
    assert np.all(omega[1:] > exact)  # consistent mass is an upper bound


def test_free_free_bar_matches_the_discrete_dispersion_relation():
    # the uniform chain's modes are exactly cos(n pi x/L) sampled at the nodes, with
    # omega_h^2 = (c/h)^2 6 (1 - cos kh)/(2 + cos kh), k = n pi/L
    n_elements, L, EA, rhoA = 12, 2.0, 3.0, 0.5
    h, c = L / n_elements, math.sqrt(EA / rhoA)
    M, K = fe.bar_model(n_elements, L, EA, rhoA)
    kh = np.arange(n_elements + 1) * math.pi / n_elements
    discrete = c / h * np.sqrt(6 * (1 - np.cos(kh)) / (2 + np.cos(kh)))
    assert np.allclose(fe.natural_frequencies(M, K), discrete, rtol=1e-12, atol=1e-7)


def test_free_free_bar_converges_at_second_order():
    errors = [free_free_bar_error(n)[1] for n in (8, 16, 32)]
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(e > 0 for e in errors)
    assert ratios == pytest.approx([4.0, 4.0], rel=0.02)


def test_clamped_free_bar():
    L, EA, rhoA = 1.5, 2.0, 1.0
    M, K = fe.bar_model(60, L, EA, rhoA, clamped_left=True)
    omega = fe.natural_frequencies(M, K, 3)
    n = np.arange(1, 4)
    exact = (2 * n - 1) * math.pi * math.sqrt(EA / rhoA) / (2 * L)
    assert np.allclose(omega, exact, rtol=1e-3)
    assert omega[0] > 0.1  # no rigid mode once clamped


def cantilever_roots(count):
    """Roots of cos(b) cosh(b) = -1, bracketed near (2n - 1) pi / 2."""
    f = lambda b: math.cos(b) * math.cosh(b) + 1.0
    return np.array([brentq(f, (n - 0.5) * math.pi - 1.0, (n - 0.5) * math.pi + 1.0)
                     for n in range(1, count + 1)])


def test_cantilever_bending_frequencies():
    L, EA, EI, rhoA = 1.0, 1e4, 1.0, 1.0
    M, K, dofs = fe.frame_model(20, L, EA, EI, rhoA, clamped_left=True)
    assert dofs[0].tolist() == [-1, -1, -1]
    assert dofs[-1].tolist() == [K.shape[0] - 3, K.shape[0] - 2, K.shape[0] - 1]
    omega, shapes = fe.natural_modes(M, K)
    v_dofs = np.concatenate([dofs[1:, 1], dofs[1:, 2]])
    bending = [i for i in range(omega.size)
               if np.sum(shapes[v_dofs, i] ** 2) > 0.99 * np.sum(shapes[:, i] ** 2)]
    exact = cantilever_roots(3) ** 2 * math.sqrt(EI / (rhoA * L**4))
    assert cantilever_roots(1)[0] == pytest.approx(1.875104, abs=1e-6)  # sanity of the root finder
    assert np.allclose(omega[bending[:3]], exact, rtol=1e-4)
    # the axial modes are those of a clamped-free rod
    axial = [i for i in range(omega.size) if i not in bending]
    assert omega[axial[0]] == pytest.approx(math.pi / 2 * math.sqrt(EA / rhoA) / L, rel=1e-3)


def test_free_free_frame_has_three_rigid_modes():
    M, K, dofs = fe.frame_model(6, 1.0, EA=50.0, EI=1.0, rhoA=1.0, clamped_left=False)
    assert dofs.tolist() == np.arange(21).reshape(7, 3).tolist()
    omega = fe.natural_frequencies(M, K, 4)
    assert np.all(omega[:3] < 1e-6 * omega[3])
    assert omega[3] > 1.0


def test_one_element_in_paper_units_has_its_elastic_mode_at_exactly_one():
    for length in (1.0, 0.037):
        EA, rhoA = fe.paper_bar_properties(m=1.0, k=1.0, length=length)
        M, K = fe.bar_model(1, length, EA, rhoA)
        omega, shapes = fe.natural_modes(M, K)
        assert omega[0] < 1e-7
        assert omega[1] == pytest.approx(1.0, abs=1e-14)
        # m and k are the modal mass and stiffness of phi = [1, -1]
        phi = np.array([1.0, -1.0])
        assert phi @ M @ phi == pytest.approx(1.0, abs=1e-14)
        assert phi @ K @ phi == pytest.approx(1.0, abs=1e-14)
        # the paper's m is the diagonal of the consistent mass; its k is 4 EA/l
        assert M[0, 0] == pytest.approx(1.0) and K[0, 0] == pytest.approx(0.25)


def test_paper_units_approach_the_continuum_value_from_above():
    continuum = math.pi / (2 * math.sqrt(3))
    EA, rhoA = fe.paper_bar_properties()
    first_elastic = lambda n: fe.natural_frequencies(*fe.bar_model(n, 1.0, EA, rhoA), 2)[1]
    # two elements give exactly 1 as well: the mid node is a node of the mode, and each half
    # is a clamped-free element with the one-element rod's omega^2 = 12 EA/(rhoA l^2)
    assert first_elastic(2) == pytest.approx(1.0, abs=1e-14)
    previous = 1.0
    for n in (3, 5, 10, 20, 80):
        omega = first_elastic(n)
        assert continuum < omega < previous
        previous = omega
    assert previous == pytest.approx(continuum, rel=1e-4)


def test_rayleigh_damping_hits_the_two_prescribed_ratios():
    M, K = fe.bar_model(10, clamped_left=True)
    omega, shapes = fe.natural_modes(M, K)
    targets = {1: 0.02, 4: 0.05}
    C = fe.rayleigh_damping(M, K, (omega[1], targets[1]), (omega[4], targets[4]))
    modal_C = shapes.T @ C @ shapes  # shapes are M-orthonormal: zeta_i = C_ii/(2 omega_i)
    zeta = np.diag(modal_C) / (2 * omega)
    assert zeta[1] == pytest.approx(targets[1], rel=1e-10)
    assert zeta[4] == pytest.approx(targets[4], rel=1e-10)
    assert np.allclose(modal_C - np.diag(np.diag(modal_C)), 0.0, atol=1e-10)  # stays classical
    assert zeta[2] < max(targets.values())  # between the two anchors the ratio dips


def test_mass_and_stiffness_damping_ratios():
    M, K = fe.bar_model(6)
    omega, shapes = fe.natural_modes(M, K)
    zeta_mass = np.diag(shapes.T @ fe.mass_damping(M, 0.3) @ shapes)[1:] / (2 * omega[1:])
    zeta_stiff = np.diag(shapes.T @ fe.stiffness_damping(K, 0.01) @ shapes)[1:] / (2 * omega[1:])
    assert np.allclose(zeta_mass, 0.3 / (2 * omega[1:]))
    assert np.allclose(zeta_stiff, 0.01 * omega[1:] / 2)
    # only the mass-shaped matrix brakes the rigid translation
    ones = np.ones(M.shape[0])
    assert np.allclose(fe.stiffness_damping(K, 0.01) @ ones, 0.0)
    assert ones @ fe.mass_damping(M, 0.3) @ ones == pytest.approx(0.3 * 1.0)


def test_modal_damping_ratios_helper():
    M, K = fe.bar_model(8)
    C = fe.rayleigh_damping(M, K, (2.0, 0.01), (10.0, 0.03))
    omega = fe.natural_frequencies(M, K)
    zeta = fe.modal_damping_ratios(M, K, C)
    assert np.isnan(zeta[0])  # the rigid mode has no ratio
    alpha, beta = fe.rayleigh_coefficients((2.0, 0.01), (10.0, 0.03))
    assert np.allclose(zeta[1:], alpha / (2 * omega[1:]) + beta * omega[1:] / 2, rtol=1e-10)


def test_natural_frequencies_accepts_sparse():
    import scipy.sparse
    M, K = fe.bar_model(5)
    dense = fe.natural_frequencies(M, K, 3)
    sparse = fe.natural_frequencies(scipy.sparse.csr_array(M), scipy.sparse.csr_array(K), 3)
    assert np.allclose(dense, sparse)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="length"):
        fe.bar_element(0.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="n_elements"):
        fe.assemble_chain(*fe.bar_element(1.0, 1.0, 1.0), 0)
    with pytest.raises(ValueError, match="distinct"):
        fe.rayleigh_coefficients((1.0, 0.1), (1.0, 0.2))
