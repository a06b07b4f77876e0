"""The controlled contact pair (UKP) in physical units: magnetic circuit, drive, paper's units.

Paper (Barauskas 1992, eqs. 14-19, Fig. 1): a ferrite magnetostrictive rod (length ``l``,
width ``b``, height ``h``, cross-section ``S1 = b h``) carries a coil of ``n`` turns with
current ``I(t) = I_c + I_a sin(omega t)`` (14). It stands on two end supports on a
ferromagnetic plate; the flux closes through the rod, two air gaps (length ``h_gap``, area
``S2`` each) and the plate. The current pulls each end onto the plate with ``F_N`` (15) and,
through the magnetostrictive law (16) ``sigma = c^H eps - e_M H``, loads the rod with a pair
of opposite end forces ``P1 = H_c S1 e_M``, ``P = H_a S1 e_M`` (18).

The paper uses ``h`` both for the rod's height and for the air gap; here they are
``height_m`` and ``gap_m``. SI units throughout: m, kg, s, A, N, T, H/m. The plate's
reluctance is neglected (infinitely permeable), as is flux leakage; the material is on the
linear part of its magnetisation curve (paper, after 15). Functions use plain arithmetic so
they accept floats, numpy arrays (e.g. ``I(t)`` on a time grid) or sympy quantities.

Magnetic circuit (our derivation, used by default). Magnetomotive force ``n I`` drives the
flux ``Phi`` through the core reluctance ``l/(mu_r mu0 S1)`` in series with two gaps
``h_gap/(mu0 S2)``::

    Phi = n I / (l/(mu_r mu0 S1) + 2 h_gap/(mu0 S2))
    B_gap = Phi/S2 = mu0 n I / (l S2/(mu_r S1) + 2 h_gap)
          = mu n I / (l S2/S1 + 2 mu_r h_gap),          mu = mu_r mu0 (absolute)
    F_N  = B_gap^2 S2 / (2 mu0)          per end (Maxwell stress on the pole face)     (15)
    H    = Phi/(mu S1) = n I / (l + 2 mu_r h_gap S1/S2)   field in the core            (19)

Disagreements with the paper as printed (OCR checked against the scan's layout):

- (15) prints ``F_N = (mu I n/(l S2/S1 + 2 h))^2 S2/(2 mu0)``. It is dimensionally right
  only with ``mu`` the absolute permeability, and then it equals the derivation with the gap
  term ``2 h`` in place of ``2 mu_r h``: it treats the gaps as if they had the core's
  permeability. It agrees with the circuit when ``h_gap = 0`` (or ``mu_r = 1``) and otherwise
  overestimates ``F_N`` by ``((l S2/S1 + 2 mu_r h)/(l S2/S1 + 2 h))^2``.
- (19) prints ``H = I n/(mu0 (l + 2 h S1/S2))``, which has units A/H, not A/m. Dropping the
  ``1/mu0`` gives the derivation, again with ``2 h`` in place of ``2 mu_r h``.
- ``printed=True`` in :func:`normal_force` and :func:`field_amplitudes` evaluates those
  readings (15 with absolute ``mu``, 19 without ``1/mu0``) so the book can show the difference.

Paper's units (text after 19): ``m = rho b h l/3``, ``k = 4 c^H b h/l``, ``mu = nu b h l/3``
(the modal mass, stiffness and damping of the one-element rod's elastic mode, see
:mod:`vibrocontact.fe`); dimensionless ``omega~ = omega sqrt(m/k)``, ``t~ = t sqrt(k/m)``,
``mu~ = mu/sqrt(m k)``, forces ``F~ = F mu~/P``, ``U~ = U mu sqrt(k/m)/P``,
``U'~ = U' mu/P``. In these units the equation ``m U'' + mu U' + k U = P sin(omega t) + F``
becomes ``U~'' + mu~ U~' + U~ = mu~ sin(omega~ t~) + F~``: the drive amplitude is ``mu~``
(the paper's "P = mu sin(omega t)") and the 1-DOF resonant amplitude is 1.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from . import fe

#: vacuum permeability mu0 [H/m] (CODATA 2018)
MU0 = 1.25663706212e-6


def normal_force(current_A, turns, length_m, core_area_m2, gap_m, gap_area_m2,
                 relative_permeability, printed=False, mu0=MU0):
    """Magnetic pull ``F_N`` [N] on each end support, eq. (15); always >= 0 (attraction).

    ``current_A`` is ``I`` [A] (scalar or array; ``F_N`` goes as ``I^2``, so the sign of the
    current does not matter), ``turns`` ``n``, rod ``length_m`` ``l``, ``core_area_m2``
    ``S1 = b h``, ``gap_m`` ``h_gap``, ``gap_area_m2`` ``S2``, ``relative_permeability``
    ``mu_r`` of the ferrite. Default: the reluctance-network result (module docstring);
    ``printed=True``: the paper's printed (15) with absolute ``mu = mu_r mu0``.
    """
    mu = relative_permeability * mu0
    gap_term = 2 * gap_m if printed else 2 * relative_permeability * gap_m
    gap_flux_density = mu * current_A * turns / (length_m * gap_area_m2 / core_area_m2 + gap_term)
    return gap_flux_density**2 * gap_area_m2 / (2 * mu0)


def core_field(current_A, turns, length_m, core_area_m2, gap_m, gap_area_m2,
               relative_permeability, printed=False):
    """Magnetic field ``H`` [A/m] along the rod's axis for coil current ``current_A`` [A], eq. (19).

    Default: ``H = n I/(l + 2 mu_r h_gap S1/S2)`` from the reluctance network; ``printed=True``:
    the paper's (19) without its dimensionally wrong ``1/mu0``, ``n I/(l + 2 h_gap S1/S2)``.
    Positive ``H`` for positive ``I``.
    """
    gap_factor = 1 if printed else relative_permeability
    return turns * current_A / (length_m + 2 * gap_factor * gap_m * core_area_m2 / gap_area_m2)


def field_amplitudes(bias_current_A, ac_current_A, turns, length_m, core_area_m2, gap_m,
                     gap_area_m2, relative_permeability, printed=False):
    """``(H_c, H_a)`` [A/m]: the core field's constant part and the amplitude of its
    alternating part for ``I = I_c + I_a sin(omega t)``, eq. (19). The circuit is linear, so
    each is :func:`core_field` of its current."""
    args = (turns, length_m, core_area_m2, gap_m, gap_area_m2, relative_permeability, printed)
    return core_field(bias_current_A, *args), core_field(ac_current_A, *args)


def magnetostrictive_force(field_A_per_m, core_area_m2, e_M_T):
    """End force [N] of the magnetostrictive stress, eq. (18): ``P = H S1 e_M``.

    ``field_A_per_m`` ``H`` [A/m], ``core_area_m2`` ``S1`` [m^2], ``e_M_T`` the magnetostrictive
    stress coefficient ``e_M11`` [N/(A m) = T] of (16) ``sigma = c^H eps - e_M H``. In (17) the
    force acts as ``+P`` on the left end and ``-P`` on the right (positive to the right):
    a pair that stretches the rod when ``P < 0`` and compresses it when ``P > 0``.
    """
    return field_A_per_m * core_area_m2 * e_M_T


def modulation_depth(bias_current_A, ac_current_A):
    """Depth ``alpha`` of the normal-force modulation caused by the drive current.

    ``F_N ∝ I^2`` with ``I = I_c + I_a sin(wt)`` gives
    ``F_N ∝ (I_c^2 + I_a^2/2) + 2 I_c I_a sin(wt) - (I_a^2/2) cos(2wt)``; ``alpha`` is the
    amplitude of the ``sin(wt)`` part over the mean, ``2 I_c I_a/(I_c^2 + I_a^2/2)``
    (the paper's alpha of Fig. 4a; the ``2 w`` part is left out of that model).
    """
    return 2 * bias_current_A * ac_current_A / (bias_current_A**2 + ac_current_A**2 / 2)


@dataclass(frozen=True)
class UKPCase:
    """A physical controlled contact pair. All values are SI, the unit is in each name.

    Material fields describe a magnetostrictive ferrite; the values used in
    :func:`example_ferrite_ukp` are illustrative, not measured data.
    """
    length_m: float                 #: rod length l
    width_m: float                  #: rod width b
    height_m: float                 #: rod height h (not the air gap)
    density_kg_per_m3: float        #: rho
    youngs_modulus_H_Pa: float      #: c^H_11, stiffness at constant field
    e_M_T: float                    #: magnetostrictive stress coefficient e_M11 [N/(A m)]
    relative_permeability: float    #: mu_r = mu/mu0 on the linear part of the B-H curve
    damping_nu_kg_per_m3_s: float   #: nu, the paper's "spatial" damping coefficient
    turns: int                      #: n
    gap_m: float                    #: air gap h_gap at each support
    gap_area_m2: float              #: S2, pole face area of each support
    friction_coefficient: float     #: k_f
    bias_current_A: float           #: I_c
    ac_current_A: float             #: I_a
    pull_force_N: float             #: F, steady tangential pull on the right end
    omega_rad_per_s: float          #: drive frequency omega

    @property
    def core_area_m2(self) -> float:
        """``S1 = b h`` [m^2]."""
        return self.width_m * self.height_m

    def _circuit(self):
        return (self.turns, self.length_m, self.core_area_m2, self.gap_m, self.gap_area_m2,
                self.relative_permeability)


def normal_force_of(case: UKPCase, current_A=None, printed=False):
    """``F_N`` [N] per end for ``case`` at ``current_A`` (default: the bias current ``I_c``)."""
    current_A = case.bias_current_A if current_A is None else current_A
    return normal_force(current_A, *case._circuit(), printed=printed)


def drive_amplitude(case: UKPCase, printed=False):
    """``P = H_a S1 e_M`` [N], the amplitude of the alternating end-force pair, eqs. (18-19)."""
    _, H_a = field_amplitudes(case.bias_current_A, case.ac_current_A, *case._circuit(), printed=printed)
    return magnetostrictive_force(H_a, case.core_area_m2, case.e_M_T)


def rod_properties(case: UKPCase) -> tuple[float, float, float]:
    """``(length_m, EA_N, rhoA_kg_per_m)`` of the rod, for :func:`vibrocontact.fe.bar_model`;
    the matching damping is ``fe.mass_damping(M, nu/rho)``."""
    area = case.core_area_m2
    return case.length_m, case.youngs_modulus_H_Pa * area, case.density_kg_per_m3 * area


@dataclass(frozen=True)
class PaperUnits:
    """The paper's reference quantities (text after eq. 19) and the scales they imply.

    A dimensionless value is the physical one divided by the scale (``U~ = U/displacement_m``).
    """
    mass_kg: float                  #: m = rho b h l/3
    stiffness_N_per_m: float        #: k = 4 c^H b h/l
    damping_kg_per_s: float         #: mu = nu b h l/3
    drive_amplitude_N: float        #: P

    @property
    def damping(self) -> float:
        """``mu~ = mu/sqrt(m k)`` (dimensionless)."""
        return self.damping_kg_per_s / math.sqrt(self.mass_kg * self.stiffness_N_per_m)

    @property
    def frequency_rad_per_s(self) -> float:
        """``sqrt(k/m)``: ``omega~ = omega/frequency``."""
        return math.sqrt(self.stiffness_N_per_m / self.mass_kg)

    @property
    def time_s(self) -> float:
        """``sqrt(m/k)``: ``t~ = t/time_s``."""
        return math.sqrt(self.mass_kg / self.stiffness_N_per_m)

    @property
    def force_N(self) -> float:
        """``P/mu~``: ``F~ = F mu~/P = F/force_N``."""
        return self.drive_amplitude_N / self.damping

    @property
    def displacement_m(self) -> float:
        """``P sqrt(m/k)/mu``: ``U~ = U mu sqrt(k/m)/P = U/displacement_m``."""
        return self.drive_amplitude_N * self.time_s / self.damping_kg_per_s

    @property
    def velocity_m_per_s(self) -> float:
        """``P/mu``: ``U'~ = U' mu/P = U'/velocity_m_per_s``."""
        return self.drive_amplitude_N / self.damping_kg_per_s


@dataclass(frozen=True)
class DimensionlessUKP:
    """A UKP case in the paper's dimensionless groups (all values without units)."""
    omega: float                    #: omega~ = omega sqrt(m/k)
    damping: float                  #: mu~ = mu/sqrt(m k); also the drive amplitude P~
    friction_force: float           #: (k_f F_N)~ = k_f F_N mu~/P, per end (paper: 0.019)
    pull_force: float               #: F~ = F mu~/P (paper: (k_f F_N)~/2)
    modulation_depth: float         #: alpha of F_N(t) = F_N (1 + alpha sin wt)


def paper_units(case: UKPCase, printed=False) -> PaperUnits:
    """The paper's ``m``, ``k``, ``mu`` and ``P`` for ``case``; see :class:`PaperUnits`."""
    volume = case.core_area_m2 * case.length_m
    return PaperUnits(
        mass_kg=case.density_kg_per_m3 * volume / 3,
        stiffness_N_per_m=4 * case.youngs_modulus_H_Pa * case.core_area_m2 / case.length_m,
        damping_kg_per_s=case.damping_nu_kg_per_m3_s * volume / 3,
        drive_amplitude_N=drive_amplitude(case, printed=printed),
    )


def to_dimensionless(case: UKPCase, printed=False) -> tuple[PaperUnits, DimensionlessUKP]:
    """Reference units and dimensionless groups of a physical case.

    ``F_N`` is taken at the bias current (the mean pull is ``F_N (1 + I_a^2/(2 I_c^2))``;
    the paper's model keeps only the first harmonic, see :func:`modulation_depth`).
    """
    units = paper_units(case, printed=printed)
    friction_N = case.friction_coefficient * normal_force_of(case, printed=printed)
    return units, DimensionlessUKP(
        omega=case.omega_rad_per_s / units.frequency_rad_per_s,
        damping=units.damping,
        friction_force=friction_N / units.force_N,
        pull_force=case.pull_force_N / units.force_N,
        modulation_depth=modulation_depth(case.bias_current_A, case.ac_current_A),
    )


@dataclass(frozen=True)
class PhysicalLoads:
    """Physical values of the dimensionless groups, for a given :class:`PaperUnits`."""
    omega_rad_per_s: float
    damping_kg_per_s: float         #: mu
    friction_force_N: float         #: k_f F_N per end
    pull_force_N: float             #: F
    drive_amplitude_N: float        #: P


def from_dimensionless(groups: DimensionlessUKP, units: PaperUnits) -> PhysicalLoads:
    """Invert :func:`to_dimensionless`: physical frequency, damping and forces.

    ``units`` supplies ``m``, ``k`` and ``P``; the damping ``mu = mu~ sqrt(m k)`` comes from
    ``groups`` (so ``units.damping_kg_per_s`` is not used).
    """
    mu = groups.damping * math.sqrt(units.mass_kg * units.stiffness_N_per_m)
    force_scale = units.drive_amplitude_N / groups.damping
    return PhysicalLoads(
        omega_rad_per_s=groups.omega * units.frequency_rad_per_s,
        damping_kg_per_s=mu,
        friction_force_N=groups.friction_force * force_scale,
        pull_force_N=groups.pull_force * force_scale,
        drive_amplitude_N=units.drive_amplitude_N,
    )


def example_ferrite_ukp(friction_force=0.019, damping=0.1, omega=1.0) -> UKPCase:
    """An illustrative ferrite UKP whose dimensionless groups are the paper's case.

    ILLUSTRATIVE NUMBERS, not measured data: a 50 x 5 x 5 mm rod of a nickel-type
    magnetostrictive ferrite (rho = 5300 kg/m^3, c^H = 160 GPa, e_M = 300 N/(A m),
    mu_r = 100), 200 turns, 50 um gaps under 5 x 5 mm supports, k_f = 0.2, drive current
    amplitude I_a = 20 mA. Three values are then solved for, not chosen:

    - ``nu`` so that ``mu~ = damping`` (``mu~ = (nu/rho) sqrt(m/k)``; default 0.1, the
      project's default, a Q of 10 — far more damping than a real ferrite's),
    - the bias current ``I_c`` so that ``(k_f F_N)~ = friction_force`` (default 0.019, the
      paper's value; ``(k_f F_N)~ ∝ I_c^2/I_a``),
    - the pull ``F`` so that ``F~ = (k_f F_N)~/2`` (the paper's), and ``omega`` from ``omega~``.

    With the defaults ``I_c`` is about 0.5 A and the core induction about 0.2 T, below a
    ferrite's saturation; ``omega~ = 1`` is about 61 kHz and the rod's first elastic mode
    (``omega~ = 0.9069``) about 55 kHz.
    """
    base = UKPCase(
        length_m=0.05, width_m=0.005, height_m=0.005,
        density_kg_per_m3=5300.0, youngs_modulus_H_Pa=160e9, e_M_T=300.0,
        relative_permeability=100.0, damping_nu_kg_per_m3_s=0.0,
        turns=200, gap_m=50e-6, gap_area_m2=0.005 * 0.005,
        friction_coefficient=0.2, bias_current_A=1.0, ac_current_A=0.02,
        pull_force_N=0.0, omega_rad_per_s=0.0,
    )
    units = paper_units(base)
    nu = damping * base.density_kg_per_m3 * units.frequency_rad_per_s
    force_scale = units.drive_amplitude_N / damping
    # F_N is proportional to I_c^2, so scale the unit-current pull
    pull_per_A2 = base.friction_coefficient * normal_force_of(base, 1.0)
    bias = math.sqrt(friction_force * force_scale / pull_per_A2)
    return dataclasses.replace(
        base, damping_nu_kg_per_m3_s=nu, bias_current_A=bias,
        pull_force_N=friction_force / 2 * force_scale,
        omega_rad_per_s=omega * units.frequency_rad_per_s,
    )


def dimensionless_rod(n_elements: int, damping: float = 0.1, damping_shape: str = "mass"):
    """``(M, K, C)`` of the UKP rod in the paper's units (``m = k = 1``, so ``mu = mu~``).

    ``n_elements`` equal bar elements on a rod of unit length, DOFs the axial node
    displacements ``U~`` (positive to the right). ``damping_shape``: ``"mass"`` gives the
    paper's ``C = (mu/m) M = mu~ M``; ``"stiffness"`` gives ``C = mu~ K``; ``"rayleigh"``
    gives ``C = (mu~/2)(M + K)``. All three give the one-element elastic mode
    ``phi = [1, -1]`` the modal damping ``mu~``; the mass part brakes a rigid slide (with
    force ``3 mu~ V~`` for the mass shape: the rod's mass is ``3 m``).
    """
    EA, rhoA = fe.paper_bar_properties(m=1.0, k=1.0, length=1.0)
    M, K = fe.bar_model(n_elements, 1.0, EA, rhoA)
    if damping_shape == "mass":
        C = fe.mass_damping(M, damping)
    elif damping_shape == "stiffness":
        C = fe.stiffness_damping(K, damping)
    elif damping_shape == "rayleigh":
        # half from each shape: the one-element mode [1, -1] (modal m = k = 1) keeps mu~
        C = fe.mass_damping(M, damping / 2) + fe.stiffness_damping(K, damping / 2)
    else:
        raise ValueError(f"damping_shape must be 'mass', 'stiffness' or 'rayleigh', "
                         f"got {damping_shape!r}")
    return M, K, C


# ------------------------------------------------------------------ the two readings of h in (15)

#: Illustrative height [m] of ferrite end supports for the second reading of ``h`` in (15)
#: (:func:`normal_force_on_supports`); not a value from the paper.
EXAMPLE_SUPPORT_HEIGHT_M = 1e-3


def normal_force_on_supports(current_A, turns, length_m, core_area_m2, support_height_m,
                             support_area_m2, relative_permeability, mu0=MU0):
    """``F_N`` [N] per support when ``h`` is the height of ferrite end supports.

    The second reading of the paper's (15): the rod stands on two supports of the core's
    ferrite (height ``h = support_height_m``, section ``S2 = support_area_m2``) that touch the
    plate without an air gap. The circuit is then ``l/(mu S1) + 2 h/(mu S2)`` (all ferrite)
    and the Maxwell pull on each contact face gives exactly the printed (15),
    ``F_N = (mu n I/(l S2/S1 + 2 h))^2 S2/(2 mu0)`` with ``mu = mu_r mu0`` absolute; the core
    field is then (19) without its ``1/mu0`` (:func:`core_field_on_supports`).
    """
    mu = relative_permeability * mu0
    reluctance = length_m / (mu * core_area_m2) + 2 * support_height_m / (mu * support_area_m2)
    flux = turns * current_A / reluctance
    return (flux / support_area_m2) ** 2 * support_area_m2 / (2 * mu0)


def core_field_on_supports(current_A, turns, length_m, core_area_m2, support_height_m,
                           support_area_m2, relative_permeability):
    """``H`` [A/m] in the core for the ferrite-support reading: ``n I/(l + 2 h S1/S2)``."""
    return turns * current_A / (length_m + 2 * support_height_m * core_area_m2 / support_area_m2)


def h_readings(case: UKPCase | None = None, support_height_m: float = EXAMPLE_SUPPORT_HEIGHT_M,
               friction_force: float = 0.019, damping: float = 0.1) -> dict:
    """Numbers of the two readings of ``h`` in (15), for the illustrative ferrite.

    ``"air gap"``: ``h`` is the air gap ``case.gap_m`` under each support (our derivation,
    :func:`normal_force`); ``"ferrite supports"``: ``h`` is the height ``support_height_m`` of
    ferrite supports standing on the plate (:func:`normal_force_on_supports`). For each
    reading (a dict): ``h_m``; ``F_N_per_A2`` [N/A^2] of the reading's circuit and
    ``printed_F_N_per_A2`` of the printed (15) with the same ``h``; ``printed_over_circuit``
    (their ratio: how much (15) overstates ``F_N``); ``H_per_A`` [1/m] of the reading's
    core field and ``printed_H_per_A`` (19 without its ``1/mu0``); ``bias_current_A``,
    the ``I_c`` that gives the paper's ``(k_f F_N)~ = friction_force`` with the reading's
    circuit (the drive ``P`` changes with the circuit too, and ``(k_f F_N)~ = k_f F_N mu~/P``),
    and ``core_induction_T`` at that ``I_c``.
    """
    case = example_ferrite_ukp(friction_force, damping) if case is None else case
    n, l, S1, S2, mu_r = (case.turns, case.length_m, case.core_area_m2, case.gap_area_m2,
                          case.relative_permeability)
    out = {}
    for name, h in (("air gap", case.gap_m), ("ferrite supports", support_height_m)):
        if name == "air gap":
            pull = normal_force(1.0, n, l, S1, h, S2, mu_r)
            field = core_field(1.0, n, l, S1, h, S2, mu_r)
        else:
            pull = normal_force_on_supports(1.0, n, l, S1, h, S2, mu_r)
            field = core_field_on_supports(1.0, n, l, S1, h, S2, mu_r)
        printed_pull = normal_force(1.0, n, l, S1, h, S2, mu_r, printed=True)
        printed_field = core_field(1.0, n, l, S1, h, S2, mu_r, printed=True)
        drive = field * case.ac_current_A * S1 * case.e_M_T          # P = H_a S1 e_M
        # (k_f F_N)~ = k_f F_N mu~ / P with F_N = pull I_c^2
        bias = math.sqrt(friction_force * drive / (damping * case.friction_coefficient * pull))
        out[name] = dict(h_m=h, F_N_per_A2=pull, printed_F_N_per_A2=printed_pull,
                         printed_over_circuit=printed_pull / pull, H_per_A=field,
                         printed_H_per_A=printed_field, bias_current_A=bias,
                         core_induction_T=mu_r * MU0 * field * bias)
    return out
