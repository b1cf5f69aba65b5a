"""Generate the validation page, docs/validation.md, and its figures in docs/figures/.

    python3 docs/make_validation.py            # a few minutes on 2 cores

Every number on the page comes from this script: it runs the bundled cases
(sph1d.run) and, for each case and each operator/boundary combination, a
convergence study over four resolutions (sph1d.convergence.convergence),
then writes the tables and figures. Nothing on the page is typed by hand
except the prose around the tables, which says what to expect (the
operators' lattice biases and the ghosts' orders, docs/components.md) and is
checked by the tables beside it.

Time integration is exact (``exponential``) wherever the source is constant;
the oscillating bed of the Stokes film uses the case's own ``radau`` at rtol
1e-8, whose error (1e-10 U0) is far below the spatial one. So every error
on the page is the spatial error of the discretisation.
"""

from __future__ import annotations

import datetime as _dt
import sys
import time
import warnings
from pathlib import Path

import numpy as np

import sph1d
from sph1d import plotting
from sph1d.convergence import BoundaryMismatchWarning, convergence
from sph1d.errors import SPH1DError
from sph1d.fixed import analysis
from sph1d.fixed import plotting as fixed_plotting
from sph1d.moving import plotting as moving_plotting

DOCS = Path(__file__).resolve().parent
FIGURES = DOCS / "figures"
PAGE = DOCS / "validation.md"

RESOLUTIONS = [20, 40, 80, 160]

#: (laplacian, correction, label)
OPERATORS = [
    ("brookshaw", "none", "Brookshaw"),
    ("brookshaw", "kernel_gradient", "Brookshaw + kernel-gradient corr. (the paper's)"),
    ("brookshaw", "shepard", "Brookshaw + Shepard"),
    ("morris", "none", "Morris (eta^2 = 0.01 h^2)"),
    ("espanol_revenga", "none", "Espanol-Revenga"),
    ("schwaiger", "none", "Schwaiger"),
    ("fatehi_manzari", "none", "Fatehi-Manzari"),
    ("direct_difference", "none", "direct W'' (difference form)"),
]

#: ghost family -> (component at a value end, component at a gradient end)
BOUNDARIES = {
    "paper": ("shepard_ghost", "gradient_ghost"),
    "mirror": ("antisymmetric_ghost", "symmetric_ghost"),
    "curvature": ("curvature_ghost", "symmetric_ghost"),
    "none": ("none", "none"),
}
BOUNDARY_TEXT = {
    "paper": "the paper's equal-value ghost layers: shepard_ghost at a wall, gradient_ghost at a surface",
    "mirror": "mirror ghosts: antisymmetric_ghost about a wall value, symmetric_ghost at a zero-gradient end",
    "curvature": "mirror ghosts plus the wall curvature of a forced flow: curvature_ghost at a wall,"
    " symmetric_ghost at a zero-gradient end; without a source the curvature is zero and this is the mirror",
    "none": "no ghosts: the particles near an end see a truncated kernel (boundary none), and a wall value"
    " is not imposed at all",
}

#: (bundled case the study starts from, heading, what it tests)
CASES = [
    (
        "channel_flow",
        "Film flow down an incline (the paper's case, Re = 1)",
        "V_t = nu V_yy + g sin(theta), no slip at the bed, no shear at the free surface. The source makes "
        "the wall curvature non-zero, which the mirror misses and the curvature ghost restores.",
    ),
    (
        "poiseuille",
        "Start-up Poiseuille flow",
        "Two walls at rest and a body force (Morris, Fox & Zhu 1997; the commonly quoted series has the"
        " wrong sign, see sph1d.fixed.exact.poiseuille). "
        "Symmetric about the centre line, it is two films of half the particles.",
    ),
    (
        "couette",
        "Start-up Couette flow",
        "A moving wall and no source: the steady state is linear, which every consistent operator "
        "with mirrored ghosts reproduces exactly; the error is in the start-up.",
    ),
    (
        "stokes_film",
        "Stokes' second problem in a film (oscillating bed, free surface)",
        "A time-dependent wall value (an expression of t); the exact solution includes the start-up "
        "transient derived in sph1d.fixed.exact.stokes_film_transient.",
    ),
    (
        "heat_dirichlet",
        "Heat conduction, Dirichlet-Dirichlet",
        "Fixed temperatures at both faces, a uniform initial temperature: a jump at t = 0 at both walls.",
    ),
    (
        "heat_neumann",
        "Heat conduction, Dirichlet-Neumann",
        "A fixed temperature at y = 0 and an insulated face at y = L (the film flow's eigenbasis).",
    ),
]

#: bundled runs shown as profile figures (name, caption)
PROFILES = [
    (
        "channel_flow",
        "Figure 3 of the paper reproduced: Brookshaw without correction, the paper's ghosts, N = 25.",
    ),
    ("channel_flow_corrected", "Figure 4 of the paper reproduced: with the kernel-gradient correction."),
    ("channel_flow_mirror", "The same operator with mirror ghosts (second order)."),
    ("channel_flow_curvature", "With curvature ghosts: the steady state is exact."),
    ("channel_flow_re10", "The paper's corrected run at Re = 10."),
    ("channel_flow_re100", "The paper's corrected run at Re = 100."),
    ("poiseuille", "Start-up Poiseuille flow (Fatehi-Manzari, mirror ghosts)."),
    ("couette", "Start-up Couette flow (corrected Brookshaw, mirror ghosts)."),
    ("stokes_film", "Stokes' second problem in a film: start-up and periodic state."),
    ("heat_dirichlet", "Heat conduction between two fixed temperatures."),
    ("heat_neumann", "Heat conduction with an insulated face."),
]

#: an error below this (relative to the value scale) is round-off: a steady solve loses up to
#: cond(A) eps ~ 100 N**2 eps = 6e-10 at N = 160, times the values' size (up to 5 S for temperatures)
EXACT = 3e-9


def boundary_tables(case, family: str) -> dict[str, dict]:
    """The [boundary.*] tables of a ghost family, with the values the exact solution assumes."""
    out = {}
    for side in ("bottom", "top"):
        kind, value = case.physics.expected_boundary(side)
        name = BOUNDARIES[family][0 if kind == "value" else 1]
        out[side] = {"name": name} if name == "none" else {"name": name, kind: value}
    return out


def integrator_for(case) -> dict:
    """``exponential`` (exact in time) unless a wall value moves in time; then the case's own."""
    return {"name": "exponential"} if has_steady_state(case) else case.document()["integrator"]


def has_steady_state(case) -> bool:
    """True unless a wall value moves in time (the Stokes film has a periodic state instead)."""
    return not any(isinstance(case.physics.expected_boundary(s)[1], str) for s in ("bottom", "top"))


#: a time at which every bundled exact solution is its steady state (t* = 1e6: exp(-1e6) terms)
STEADY_T_STAR = 1.0e6


def study_of(name: str, lap: str, corr: str, family: str, *, steady: bool = False):
    """The convergence study of one combination: the start-up, or (``steady``) the steady state.

    The steady state is one sparse solve per resolution (the ``steady`` integrator) compared with
    the exact solution at t* = 1e6. Returns ``(study, None)`` or ``(None, why it failed)``.
    """
    case = sph1d.load_case(name)
    overrides = {
        "laplacian": {"name": lap, "correction": corr},
        "boundary": boundary_tables(case, family),
        "integrator": {"name": "steady"} if steady else integrator_for(case),
    }
    if steady:
        overrides["output"] = {"t_star": [STEADY_T_STAR]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BoundaryMismatchWarning)  # "none" imposes no value, on purpose
        try:
            return convergence(name, RESOLUTIONS, overrides), None
        except SPH1DError as exc:
            return None, str(exc).splitlines()[0]


def errors(study, since: float = -np.inf) -> tuple[np.ndarray, np.ndarray]:
    """Per resolution: the largest error over the output times with t* >= ``since``, and the orders."""
    keep = study["t_star"].values >= since
    e = study["linf"].isel(time=np.flatnonzero(keep)).max("time").values
    return e, analysis.observed_order(e, study["dy"].values)


#: an observed order below this at the finest resolutions means the error has stopped falling
BIAS_ORDER = 0.5


def classify(e: np.ndarray, p: np.ndarray) -> tuple[str, str]:
    """(short verdict, table cell) for the errors ``e`` and orders ``p`` of one combination."""
    if not np.all(np.isfinite(e)):
        return "fails", "fails (not finite)"
    if e[-1] <= EXACT:
        return "exact", f"**exact** ({e[-1]:.0e})"
    if e[-1] > 0.5:
        return "no BC", f"{e[-1]:.1e} (no BC)"
    q = p[-1]
    if q < -0.3:
        return "diverges", f"{e[-1]:.1e} (diverges, {q:.2f})"
    if q < BIAS_ORDER:
        return f"bias {e[-1]:.1e}", f"{e[-1]:.1e} (**bias**, {q:.2f})"
    return f"{q:.1f}", f"{e[-1]:.1e} ({q:.2f})"


def fig_name(stem: str) -> str:
    return f"figures/{stem}.png"


def run_all() -> dict:
    """Every combination of every case: ``{case: {(label, family): {"startup": .., "final": ..}}}``.

    ``startup`` is the study of the case's output times; ``final`` the steady state (one sparse
    solve per resolution) or, for the oscillating bed, the same study read at its last output time.
    """
    results: dict[str, dict] = {}
    for name, _, _ in CASES:
        steady = has_steady_state(sph1d.load_case(name))
        results[name] = {}
        for lap, corr, label in OPERATORS:
            for family in BOUNDARIES:
                startup = study_of(name, lap, corr, family)
                final = study_of(name, lap, corr, family, steady=True) if steady else None
                results[name][(label, family)] = {"startup": startup, "final": final}
        for family in ("mirror", "paper"):
            studies = []
            for _, _, label in OPERATORS:
                study, _ = results[name][(label, family)]["startup"]
                if study is not None and np.all(np.isfinite(study["linf"].values)):
                    studies.append((label, study))
            title = f"{name}: {family} ghosts, largest error over the output times"
            plotting.save(
                fixed_plotting.comparison_figure(studies, title=title),
                DOCS / fig_name(f"convergence_{name}_{family}"),
            )
        print(f"  {name}: {len(OPERATORS) * len(BOUNDARIES)} combinations done", file=sys.stderr)
    return results


def verdicts(entry: dict, family: str) -> tuple[tuple[str, str], tuple[str, str]]:
    """(start-up, final) classifications of one combination.

    Without ghosts nothing imposes the wall value: whatever the error, the verdict is "no BC".
    """
    study, failure = entry["startup"]
    if study is None:
        bad = ("fails", f"fails: {failure[:60]}")
        return bad, bad
    startup = classify(*errors(study))
    if entry["final"] is None:  # periodic: the largest error over the last period
        final = classify(*errors(study, float(study["t_star"].values[-1]) - 1.0))
    else:
        fstudy, _ = entry["final"]
        final = ("no BC", "no steady state") if fstudy is None else classify(*errors(fstudy))
    if family == "none":
        startup, final = (("no BC", c.replace("**", "")) for _, c in (startup, final))
    return startup, final


def main() -> int:
    start = time.perf_counter()
    FIGURES.mkdir(parents=True, exist_ok=True)
    lines: list[str] = []
    w = lines.append

    # -- the paper's figures and the bundled cases as shipped ----------------------
    profile_rows = []
    for name, caption in PROFILES:
        ds = sph1d.run(name)
        n = ds.sph1d.norms()
        plotting.save(fixed_plotting.profile_figure(ds), DOCS / fig_name(f"profile_{name}"))
        profile_rows.append((name, caption, ds, n))
        print(f"  profile {name}: max error {float(n['linf'].max()):.3e}", file=sys.stderr)
    results = run_all()
    elapsed = time.perf_counter() - start

    # -- the page -------------------------------------------------------------------
    w("# Validation: every bundled case and operator/boundary combination against its exact solution")
    w("")
    w(
        f"Generated by [`docs/make_validation.py`](make_validation.py) (sph1d {sph1d.__version__},"
        f" {_dt.date.today().isoformat()}, {elapsed:.0f} s on this machine); do not edit by hand, re-run"
        " the script. Errors are `max |v - v_exact|` over the particles divided by the case's value scale"
        " (V_m, v_max, V_0, U_0 or the temperature range); the observed order between two resolutions is"
        " `log(e1/e2) / log(dy1/dy2)` at fixed `h = 1.2 dy` (cubic spline). Time integration is exact"
        " (`exponential`, or `radau` at rtol 1e-8 for the oscillating bed) and steady states are one"
        " sparse solve (`steady`), so every error here is the spatial error of the discretisation."
    )
    w("")
    w(
        "What to expect (the lattice biases and ghost orders of [components.md](components.md)),"
        " and what the tables measure:"
    )
    w("")
    w("* **Uncorrected Brookshaw** carries the lattice bias of the cubic at h = 1.2 dy, eps_B = 29/1296:")
    w("  it acts as if the diffusivity were 2.24 % larger, and its error stops falling at about")
    w("  eps_B / (1 + eps_B) of the solution's scale: order 0, whatever the ghosts. Morris,")
    w("  Espanol-Revenga, Brookshaw + Shepard and the direct W'' operator carry biases of the same kind.")
    w("* **Renormalised operators** (Brookshaw + kernel-gradient correction, Schwaiger, Fatehi-Manzari)")
    w("  are exact for quadratics; their order is set by the ghosts: **second** with mirror ghosts,")
    w("  **first** with the paper's equal-value ghost layers.")
    w("* **Curvature ghosts + a renormalised operator** continue the exact solution through the wall:")
    w("  the forced flows' steady state is **exact to round-off**, the start-up second order.")
    w("* **No ghosts**: a wall value is never imposed, the error is O(1) and there is no steady state.")
    w("")

    w("## Summary: which combination converges at which order, and which carries a bias")
    w("")
    w(
        "Each cell: *start-up / steady state* (for the oscillating bed: */ periodic state*, the largest"
        " error over the last period of output times); one entry when both agree. A number is the"
        f" observed order between N = {RESOLUTIONS[-2]} and {RESOLUTIONS[-1]}"
        " of the largest error over the output times (start-up) or of the steady error; **bias** means the"
        f" error has stopped falling (order < {BIAS_ORDER}; its value at N = {RESOLUTIONS[-1]} is given);"
        f" **exact** means round-off (below {EXACT:g}); *no BC*: no ghosts, nothing imposes the wall value."
    )
    w("")
    heads = [c[0] for c in CASES]
    w("| operator | ghosts | " + " | ".join(f"`{h}`" for h in heads) + " |")
    w("|---|---|" + "---|" * len(heads))
    for _, _, label in OPERATORS:
        for family in BOUNDARIES:
            row = []
            for name in heads:
                (a, _), (b, _) = verdicts(results[name][(label, family)], family)
                row.append(a if a == b else f"{_bold(a)} / {_bold(b)}")
            w(f"| {label} | {family} | " + " | ".join(_bold(c) if "/" not in c else c for c in row) + " |")
    w("")
    w("Ghost families:")
    w("")
    for family, text in BOUNDARY_TEXT.items():
        w(f"* **{family}**: {text}.")
    w("")

    w("## The paper's Figures 3 and 4, reproduced")
    w("")
    w(
        "The reference case as bundled (`channel_flow`, `channel_flow_corrected`: H = 0.6 m, 25 particles,"
        " h = 1.2 dy, cubic spline, rk4 as in the paper), y/H against V/V_m; markers are the SPH particles,"
        " lines the exact solution. Without the correction the error grows towards the steady state and is"
        " largest at the free surface (Figure 3); with it, the error is halved (Figure 4). What is left is"
        " the first-order error of the paper's ghost layers, not of the operator (see the summary: the"
        " same operator with mirror ghosts is second order)."
    )
    w("")
    cf = {name: (ds, n) for name, _, ds, n in profile_rows}
    w("| t* | `channel_flow`: max err / V_m | `channel_flow_corrected`: max err / V_m |")
    w("|---|---|---|")
    for k in range(cf["channel_flow"][0].sizes["time"]):
        t_star = float(cf["channel_flow"][0]["t_star"][k])
        vals = [float(cf[c][1]["linf"][k]) for c in ("channel_flow", "channel_flow_corrected")]
        w(f"| {t_star:g} | {vals[0]:.3e} | {vals[1]:.3e} |")
    w("")
    eps = 29 / 1296
    e_unc = float(cf["channel_flow"][1]["linf"][-1])
    e_corr = float(cf["channel_flow_corrected"][1]["linf"][-1])
    predicted = e_corr / (1 + eps) + eps / (1 + eps) * 1.5
    w(
        f"At t* = 32 (steady) the uncorrected error is {e_unc:.4f} V_m. The uncorrected operator is"
        " (1 + eps_B) times the corrected one in every row, so its steady profile is the corrected one"
        " divided by (1 + eps_B): the error is e_corrected / (1 + eps_B) + eps_B / (1 + eps_B) V_max"
        f" = {predicted:.4f} V_m (V_max = 1.5 V_m)."
    )
    w("")
    for name, caption, _, _ in profile_rows[:2]:
        w(f"![{caption}]({fig_name(f'profile_{name}')})")
        w("")
        w(f"*{caption}*")
        w("")

    w("## Per case: the error and observed order of every combination")
    w("")
    w(
        f"Resolutions N = {', '.join(map(str, RESOLUTIONS))}. Each cell: the error at N = {RESOLUTIONS[-1]}"
        " and, in brackets, the observed order between the two finest resolutions. Two tables per case:"
        " the largest error over the output times (the start-up) and the steady-state error (for the"
        " oscillating bed the periodic state: the largest error over the last period of output times)."
        " The figures plot the start-up error"
        " against dy for every operator, with mirror ghosts and with the paper's."
    )
    w("")
    for name, heading, text in CASES:
        case = sph1d.load_case(name)
        s = case.physics.value_scale_name
        steady = has_steady_state(case)
        w(f"### {heading} (`{name}`)")
        w("")
        w(text + f" Errors relative to {s}; output times t* = {', '.join(f'{t:g}' for t in case.t_star)}.")
        w("")
        titles = (
            "start-up: largest error over the output times",
            "steady state" if steady else "periodic state",
        )
        for which, title in enumerate(titles):
            w(f"**{title}**")
            w("")
            w("| operator | " + " | ".join(BOUNDARIES) + " |")
            w("|---|" + "---|" * len(BOUNDARIES))
            for _, _, label in OPERATORS:
                row = [verdicts(results[name][(label, family)], family)[which][1] for family in BOUNDARIES]
                w(f"| {label} | " + " | ".join(row) + " |")
            w("")
        for family in ("mirror", "paper"):
            w(f"![{name}, {family} ghosts]({fig_name(f'convergence_{name}_{family}')})")
            w("")

    w("## The bundled cases as shipped")
    w("")
    w("| case | operator | ghosts (bottom / top) | N | largest error | at |")
    w("|---|---|---|---|---|---|")
    for name, _, ds, n in profile_rows:
        a = ds.attrs
        k = int(np.argmax(n["linf"].values))
        op = a["laplacian_name"] + ("" if a["correction_name"] == "none" else f" + {a['correction_name']}")
        ghosts = f"{a['boundary_bottom_name']} / {a['boundary_top_name']}"
        err = f"{float(n['linf'][k]):.3e} {a['sph1d_value_scale_name']}"
        at = f"t* = {float(ds['t_star'][k]):g}"
        w(f"| `{name}` | {op} | {ghosts} | {a['sph1d_particles']} | {err} | {at} |")
    w("")
    for name, caption, _, _ in profile_rows[2:]:
        w(f"![{caption}]({fig_name(f'profile_{name}')})")
        w("")
        w(f"*`{name}`: {caption}*")
        w("")

    sod_section(w)

    w("## Reproduce")
    w("")
    w("```")
    w("python3 docs/make_validation.py                       # this page and docs/figures/")
    w("sph1d run channel_flow -o cf.nc && sph1d plot cf.nc     # Figure 3")
    w("sph1d convergence channel_flow_mirror --particles 20,40,80,160 -o cv.nc && sph1d plot cv.nc")
    w("```")
    w("")
    PAGE.write_text("\n".join(lines), encoding="utf-8")
    print(f"wrote {PAGE} and {len(list(FIGURES.glob('*.png')))} figures in {elapsed:.0f} s", file=sys.stderr)
    return 0


SOD_PARTICLES = (720, 7200)
#: PySPH 1.0b2's own Sod example (ADKE scheme) on this set-up, as reported (not measured here)
PYSPH_L1_DENSITY = {720: 3.7e-3, 7200: 1.1e-3}


def sod_section(w) -> None:
    """Moving particles: Sod's shock tube at t = 0.15 against the exact Riemann solution."""
    from sph1d.moving.analysis import l1_norms

    w("## Moving particles: Sod's shock tube")
    w("")
    w(
        "The bundled `sod` case (Lagrangian SPH with grad-h terms, signal-velocity viscosity and Price's"
        " conductivity; left state on [-0.5, 0), right on (0, 0.5], equal masses, h = 1.2 dx of the right"
        " state) at t = 0.15 against the exact Riemann solution (Toro 2009, ch. 4). L1 is the integral over"
        " x of |q - q_exact| over [-0.4, 0.4], by the trapezoid rule over the particle positions. The"
        " equations and the other gas cases are in [gas_dynamics.md](gas_dynamics.md)."
    )
    w("")
    w("| particles | L1 density | L1 velocity | L1 pressure | PySPH 1.0b2 (ADKE) L1 density, reported |")
    w("|---|---|---|---|---|")
    runs = {}
    for n in SOD_PARTICLES:
        ds = sph1d.run("sod", [f"domain.particles={n}", "output.time=[0.15]"])
        e = l1_norms(ds).isel(time=-1)
        runs[n] = ds
        w(
            f"| {n} | {float(e['l1_density']):.3e} | {float(e['l1_velocity']):.3e} |"
            f" {float(e['l1_pressure']):.3e} | {PYSPH_L1_DENSITY[n]:.1e} |"
        )
    w("")
    orders = {}
    a, b = (l1_norms(runs[n]).isel(time=-1) for n in SOD_PARTICLES)
    for f in ("density", "velocity", "pressure"):
        orders[f] = np.log(float(a[f"l1_{f}"]) / float(b[f"l1_{f}"])) / np.log(
            SOD_PARTICLES[1] / SOD_PARTICLES[0]
        )
    w(
        "Observed orders between the two: "
        + ", ".join(f"{f} {p:.2f}" for f, p in orders.items())
        + " (first order or a little below is what discontinuities allow)."
    )
    w("")
    for n in SOD_PARTICLES:
        plotting.save(moving_plotting.gas_profile_figure(runs[n]), DOCS / fig_name(f"sod_{n}"))
        figure = fig_name(f"sod_{n}")
        w(f"![Sod's shock tube at t = 0.15 with {n} particles, over the exact solution]({figure})")
        w("")


def _bold(verdict: str) -> str:
    return f"**{verdict}**" if verdict.startswith(("bias", "exact")) else verdict


if __name__ == "__main__":
    raise SystemExit(main())
