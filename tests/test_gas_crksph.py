"""CRKSPH (``[scheme] name = "crksph"``, :mod:`sph1d.moving.gas.crksph`).

What it must show (docs/gas_dynamics.md, "CRKSPH", has the measured tables):

* the corrected kernel reproduces a linear field and its gradient to rounding, on irregular
  particles, in the interior and next to a mirror wall (with the ghosts' flipped corrections);
* momentum (periodic) and the total energy (periodic and with walls) are conserved to rounding;
* Spheral's planar Noh at 100 particles: the measured grid L1 errors within 2 %, dE/E <= 1e-13;
* Sod converges like a discontinuous solution (first order at the shock and contact);
* what it cannot take is refused when the case is read, in one line (exit 2 from the CLI).
"""

from __future__ import annotations

import numpy as np
import pytest

import sph1d
from sph1d import cli, kernels
from sph1d.errors import CaseError
from sph1d.moving.analysis import grid_l1_norms, l1_norms, observed_order, totals
from sph1d.moving.boundaries import MovingPeriodic, ReflectingWall
from sph1d.moving.density import SummationDensity
from sph1d.moving.gas import crksph, forces
from sph1d.moving.gas import eos as eos_mod
from sph1d.moving.gas.physics import GasPhysics
from sph1d.moving.system import MovingSystem

pytestmark = pytest.mark.filterwarnings("ignore::sph1d.case.DroppedParameterWarning")

#: crksph at h = 2 particle spacings, the tested one (below eta = 1.7 it is refused: a growing mode)
CRK = ['scheme.name="crksph"', 'viscosity.name="none"', 'conductivity.name="none"', "density.eta=2.0"]


class _Capture(crksph.CRKSPH):
    """The scheme, keeping the last pairs and particles it was given."""

    seen: dict = {}  # noqa: RUF012

    def forces(self, pairs, particles, gas):
        self.seen.update(pairs=pairs, particles=particles)
        return super().forces(pairs, particles, gas)


def _evaluated(ends: str, eta: float, jitter: float = 0.2, n: int = 40):
    """Pairs and particles of one evaluation on ``n`` jittered particles in [0, 1]."""
    bc = ReflectingWall() if ends == "wall" else MovingPeriodic()
    gas = GasPhysics(
        eos_mod.IdealGas(gamma=1.4),
        forces.viscosities.create("none"),
        forces.conductivities.create("none"),
        scheme=_Capture(),
    )
    system = MovingSystem(
        gas,
        kernels.create("cubic", h=1.2 / n),
        SummationDensity(eta=eta, tolerance=1e-14),
        bc,
        bc,
        0.0,
        1.0,
        np.full(n, 1.0 / n),
    )
    rng = np.random.default_rng(1)
    x = (np.arange(n) + 0.5) / n + rng.uniform(-jitter, jitter, n) / n
    system.evaluate(x, 0.3 * x, {"u": np.full(n, 2.5)}, np.full(n, eta / n))
    return _Capture.seen["pairs"], _Capture.seen["particles"]


@pytest.mark.parametrize("ends", ["wall", "periodic"])
@pytest.mark.parametrize("eta", [1.2, 2.0])
def test_the_corrected_kernel_reproduces_a_linear_field_with_the_ghosts(ends, eta):
    pairs, particles = _evaluated(ends, eta)
    corr = crksph.corrections(pairs, particles)
    f = 3.0 * particles.x - 2.0  # linear in the position, ghosts included (their own x)
    n = pairs.n
    assert np.abs(crksph.interpolate(pairs, corr, f) - f[:n]).max() < 1e-13
    assert np.abs(crksph.gradient(pairs, corr, f) - 3.0).max() < 1e-13
    # the full (not difference) form with the particle's own term, and sum_b V_b GR_ab = 0
    full = (
        pairs.onto_targets(corr.volume[pairs.j] * corr.g * f[pairs.j]) + (corr.volume * corr.self_g * f)[:n]
    )
    assert np.abs(full - 3.0).max() < 1e-12
    ones = np.ones_like(f)
    assert np.abs(crksph.interpolate(pairs, corr, ones) - 1.0).max() < 1e-14
    # the uncorrected kernel does not (near the walls, or with the jitter): the test could fail
    w_self = pairs.sigma / pairs.h * float(pairs.table(np.zeros(1))[0][0])
    kernel = pairs.sigma / pairs.h[pairs.i] * pairs.w
    plain = pairs.onto_targets(corr.volume[pairs.j] * kernel * f[pairs.j]) + (corr.volume * w_self * f)[:n]
    assert np.abs(plain - f[:n]).max() > 1e-3


def test_an_interior_velocity_gradient_is_exact_and_the_wall_ghosts_flip_b():
    pairs, particles = _evaluated("wall", 1.2)
    corr = crksph.corrections(pairs, particles)
    inner = slice(6, -6)  # the mirrored v = 0.3 x is not linear across the walls
    assert np.abs(crksph.gradient(pairs, corr, particles.v)[inner] - 0.3).max() < 1e-13
    n, src = pairs.n, particles.ghost_source
    ghosts = slice(n, n + src.size)
    np.testing.assert_array_equal(corr.a[ghosts], corr.a[src])
    np.testing.assert_array_equal(corr.b[ghosts], -corr.b[src])


@pytest.mark.parametrize("limiter", ["van_leer", "minmod"])
def test_periodic_runs_conserve_momentum_and_energy_to_rounding(limiter):
    doc = sph1d.casefile.read_case("acoustic_wave")[0]
    doc["scheme"] = {"name": "crksph", "limiter": limiter}
    doc["viscosity"] = {"name": "none"}
    doc["density"]["eta"] = 2.0
    doc["problem"]["amplitude"] = 0.05  # a wave steep enough for the viscosity to act
    ds = sph1d.run(doc, ["domain.particles=64", "output.time=[0.5]"])
    tot = totals(ds)
    e0, p0 = ds.attrs["sph1d_initial_energy"], ds.attrs["sph1d_initial_momentum"]
    assert abs(float(tot["energy"][-1]) - e0) < 1e-13 * abs(e0)
    assert abs(float(tot["momentum"][-1]) - p0) < 1e-13 * abs(e0)


#: measured grid L1 errors on Spheral's planar Noh (t = 0.6, [0.05, 0.35]) at eta = 1.7, the least
#: crksph takes, on a tube to 1.2 (120 particles, Spheral's dx) that keeps the window clear of the
#: cold gas's free edge at that kernel reach
NOH = {
    "owen": (0.06641, 0.02711, 0.01172),
    "equal": (0.06619, 0.02666, 0.01020),
}


@pytest.mark.parametrize("split", ["owen", "equal"])
def test_noh_planar_figures_and_the_energy_to_rounding(split):
    tube = ["density.eta=1.7", "domain.right=1.2", "domain.particles=120"]
    ds = sph1d.run("noh_planar", [*CRK, *tube, f'scheme.energy_split="{split}"'])
    g = grid_l1_norms(ds)
    got = [float(g[f"l1_{f}"][-1]) for f in ("density", "velocity", "internal_energy")]
    assert got == pytest.approx(list(NOH[split]), rel=0.02)
    assert abs(ds.attrs["sph1d_energy_error"]) <= 1e-13


#: measured L1 errors of Sod at t = 0.15 over [-0.4, 0.4], 180 particles, h = 2 dx (``eta = 2``)
SOD_180 = {"density": 1.078e-2, "velocity": 3.610e-2, "pressure": 1.104e-2}


def test_sod_converges_at_first_order_with_two_spacings_per_h():
    """Bound: the measured error at 180 plus 10 %, carried to 360 at order 0.8; orders in [0.8, 1.2].

    Measured at ``eta = 2``, 180 -> 360 -> 720 -> 1440: density 1.08e-2, 5.55e-3, 2.82e-3, 1.42e-3
    (orders 0.96, 0.98, 0.99), velocity 3.61e-2, 1.95e-2 (0.89), pressure 1.10e-2, 5.68e-3 (0.96):
    the first order of the shock and the contact. At the bundled ``eta = 1.2`` the density error
    stalls instead (8.46e-3, 5.40e-3, 4.04e-3, 3.53e-3 from 180 to 1440: the force floor of
    :func:`test_the_interpoint_force_converges_only_with_two_spacings_per_h`).
    """
    errs = {}
    for n in (180, 360):
        ds = sph1d.run("sod", [*CRK, f"domain.particles={n}", "output.time=[0.15]"])
        norms = l1_norms(ds)
        errs[n] = {f: float(norms[f"l1_{f}"][-1]) for f in SOD_180}
        assert abs(ds.attrs["sph1d_energy_error"]) <= 1e-13
    for f, e in SOD_180.items():
        assert errs[180][f] <= 1.1 * e, f
        assert errs[360][f] <= 1.1 * e * 0.5**0.8, f
        assert 0.8 <= observed_order([180, 360], [errs[180][f], errs[360][f]]) <= 1.2, f


def _pressure_acceleration_error(n: int, eta: float) -> float:
    """Mean |a - (-P'/rho)| / |P'| of the CRK pressure force on a smoothly stretched lattice."""
    from sph1d.moving.pairs import KernelTable
    from sph1d.moving.physics import Interactions, Particles
    from sph1d.neighbours import find_pairs

    table = KernelTable(kernels.create("cubic", h=1.0))
    xi = (np.arange(n) + 0.5) / n
    x = xi + 0.1 * np.sin(2 * np.pi * xi) / (2 * np.pi)  # spacing 0.9 to 1.1 of 1/n
    h = eta * np.gradient(x)
    found = find_pairs(x, x, table.support * h.max())
    keep = (found.i != found.j) & (np.abs(x[found.i] - x[found.j]) < table.support * h[found.i])
    i, j = found.i[keep], found.j[keep]
    _, dw = table(np.abs(x[i] - x[j]) / h[i])
    m = np.full(n, 1.0 / n)
    ones = np.ones(n)
    pairs = Interactions.build(n, i, j, x[i] - x[j], dw, table.sigma, m, h, ones, 0 * ones, table=table)
    rho = m / np.gradient(x)
    parts = Particles(n, m, h, rho, ones, 0 * ones, {"p": 1.0 + 0.5 * x, "c": ones}, {"u": ones})
    acc = crksph.CRKSPH(cl=0.0, cq=0.0).forces(pairs, parts, None).acceleration
    inner = slice(n // 10, -n // 10)
    return float(np.mean(np.abs(acc + 0.5 / rho)[inner]) / 0.5)


def test_the_interpoint_force_converges_only_with_two_spacings_per_h():
    """``GR_ab - GR_ba`` is not exactly consistent: on a stretched lattice the force's error is
    second order at h = 2 dx (measured 1.78e-3, 4.42e-4, 1.10e-4 at 200, 400, 800 particles) but
    stalls at h = 1.2 dx (1.82e-3, 1.77e-3, 1.76e-3), where the kernel's sums alias the lattice."""
    wide = [_pressure_acceleration_error(n, 2.0) for n in (200, 400, 800)]
    assert wide[0] / wide[1] > 3.5 and wide[1] / wide[2] > 3.5 and wide[2] < 2e-4
    narrow = [_pressure_acceleration_error(n, 1.2) for n in (200, 400)]
    assert narrow[1] > 1e-3 and narrow[0] / narrow[1] < 1.2


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (['scheme.name="crksph"', 'conductivity.name="none"'], "[viscosity] with [scheme] name = 'crksph'"),
        (['scheme.name="crksph"', 'viscosity.name="none"'], "[conductivity] with [scheme] name = 'crksph'"),
        ([*CRK, 'switch.name="morris_monaghan"'], "[switch] with [scheme] name = 'crksph'"),
        ([*CRK, 'scheme.limiter="superbee"'], "limiter must be one of 'van_leer', 'minmod', 'none'"),
        ([*CRK, 'scheme.riemann="hllc"'], "riemann"),
        ([*CRK, "scheme.cl=-1"], "cl must be a non-negative finite number"),
        ([*CRK, "scheme.eta_fold=0"], "eta_fold must be a positive finite number"),
        ([*CRK, 'boundary.right.name="buffer"'], "[boundary.right] name = 'buffer': [scheme] name = "),
        ([*CRK, "density.eta=1.2"], "[density] eta = 1.2: [scheme] name = 'crksph' needs eta >= 1.7"),
        ([*CRK, "density.eta=1.5"], "has a growing mode on smooth flow"),
    ],
)
def test_what_crksph_cannot_take_is_refused_in_one_line(overrides, message):
    with pytest.raises(CaseError) as err:
        sph1d.load_case("sod", overrides)
    assert message in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("end", ["reflecting_wall", "open"])
def test_a_gas_at_rest_stays_at_rest_at_the_ends_it_takes(end):
    # a buffer's uncorrected frozen kernels moved it (max |v| 3.8e-3 by t = 0.15): refused above
    rest = ["problem.right_density=1.0", "problem.right_pressure=1.0", "domain.particles=100"]
    ends = [f"boundary.{side}.name={end!r}" for side in ("left", "right")]
    ds = sph1d.run("sod", [*CRK, *rest, *ends])
    assert float(np.abs(ds["velocity"]).max()) < 1e-13  # measured 2e-15 (wall), 3e-15 (open)


def test_the_acoustic_wave_is_stable_from_the_smallest_eta_taken():
    # docs/gas_dynamics.md: with no shock to damp it, a spacing mode grew at h = 1.2, 1.3 and 1.5 dx
    # (those are refused); from 1.7 dx the error grows like grad-h SPH's phase error, about
    # linearly in t (x 2-3 from t = 1 to 3; grad-h SPH's is 2.9)
    for eta in (crksph.CRKSPH.min_eta[0], 2.0):
        ds = sph1d.run("acoustic_wave", [*CRK, "output.time=[1.0, 3.0]", f"density.eta={eta}"])
        l1 = ds.sph1d.norms()["l1_density"].values
        assert l1[1] / l1[0] < 4.0, (eta, l1)  # measured 2.05 (1.7), 2.15 (2.0)


def test_an_unstable_crksph_run_is_advised_on_its_own_viscosity():
    from sph1d.runner import RunStoppedError

    # Woodward-Colella's 1e5 pressure ratio at cfl 0.5: a negative energy at the first step
    with pytest.raises(RunStoppedError, match=r"\[scheme\] cl and cq") as err:
        sph1d.run("woodward_colella", [*CRK, "domain.particles=200"])
    assert "[viscosity] alpha" not in str(err.value)  # the gas's advice, for a section set to none


def test_crksph_off_the_plane_is_refused_before_the_run(capsys):
    with pytest.raises(CaseError, match=r"\[scheme\] name = 'crksph' is planar .*reproduce linear fields"):
        sph1d.load_case("noh_spherical", CRK)
    args = [a for o in CRK for a in ("--set", o)]
    assert cli.main(["run", "noh_spherical", *args]) == 2
    err = capsys.readouterr().err
    assert "crksph" in err and err.strip().count("\n") <= 1
