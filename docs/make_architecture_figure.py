"""Draw the data path of a run, docs/figures/architecture.png (the figure of docs/architecture.md).

    python3 docs/make_architecture_figure.py

Boxes are what a run passes along (case file, Model, System, the integrator's
time loop, Dataset, netCDF); the labels on the arrows say which module or
method makes the next one, coloured by the layer it lives in (the core, an
engine, the integrators). Matplotlib only, on the Agg canvas: no display and
no pyplot. The plain-text version of the same diagram is in
docs/architecture.md; change both together.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch, Patch

OUT = Path(__file__).resolve().parent / "figures" / "architecture.png"

#: layer -> (face colour, edge colour, legend label)
LAYERS = {
    "core": ("#dbe7f4", "#3b6ea5", "core (sph1d.*)"),
    "engine": ("#fbe3cc", "#b8621b", "an engine (sph1d.fixed, sph1d.moving): the Model's methods"),
    "integrator": ("#d9eed9", "#3f8a3f", "integrators (sph1d.integrators)"),
}

#: the boxes, top to bottom: (title, subtitle, layer of what makes it)
BOXES = [
    ("case file (TOML)", "cases/*.toml, a path, or a result's sph1d_case", "core"),
    ("validated case: a Model", "every section checked against the registries", "engine"),
    ("System, with capabilities", "LinearSystem | NonlinearSystem (fixed), MovingSystem (moving)", "engine"),
    ("integrator: one time loop", "yields (t, state) at each output time, landing on it", "integrator"),
    ("xarray Dataset", "(time, particle), exact solution beside, CF attributes", "engine"),
    ("netCDF file", "written atomically; NAME.partial.nc if the run stopped", "core"),
]

#: the steps between consecutive boxes: lines of (text, layer)
STEPS = [
    [
        ("sph1d.casefile: read_case, apply_overrides (--set)", "core"),
        ("sph1d.case.load_case: [model] name -> sph1d.model.registry", "core"),
        ("Model.from_document(doc, source)", "engine"),
    ],
    [
        ("sph1d.runner.run calls Model.prepare():", "core"),
        ("fixed: discretise -> sph1d.fixed.assembly.system_of", "engine"),
    ],
    [
        ("integrator.check(system, y0, times): refuses before the run", "integrator"),
        ("Model.simulate -> Integrator.solve(system, y0, times)", "integrator"),
    ],
    [
        ("sph1d.runner.run collects the states", "core"),
        ("Model.to_dataset(times, states)", "engine"),
        ("sph1d.results.finalise: CF + provenance attributes", "core"),
    ],
    [
        ("sph1d.results.write (sph1d.files.atomic_path)", "core"),
    ],
]


def draw() -> Figure:
    fig = Figure(figsize=(9.6, 10.4), dpi=130)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, 100)
    ax.set_ylim(0, 116)
    ax.axis("off")

    ax.text(4.0, 112.5, "How a run is put together", ha="left", va="center", fontsize=14, weight="bold")

    left, width, height = 4.0, 44.0, 7.6
    top, pitch = 102.0, 18.6
    centres = []
    for k, (title, subtitle, layer) in enumerate(BOXES):
        y = top - k * pitch
        face, edge, _ = LAYERS[layer]
        ax.add_patch(
            FancyBboxPatch(
                (left, y - height / 2),
                width,
                height,
                boxstyle="round,pad=0.4,rounding_size=1.2",
                facecolor=face,
                edgecolor=edge,
                linewidth=1.6,
            )
        )
        ax.text(left + width / 2, y + 1.4, title, ha="center", va="center", fontsize=11.5, weight="bold")
        ax.text(left + width / 2, y - 1.9, subtitle, ha="center", va="center", fontsize=7.6, color="0.25")
        centres.append(y)

    x_arrow = left + width / 2
    for k, lines in enumerate(STEPS):
        y0, y1 = centres[k] - height / 2 - 0.5, centres[k + 1] + height / 2 + 0.5
        ax.add_patch(
            FancyArrowPatch(
                (x_arrow, y0),
                (x_arrow, y1),
                arrowstyle="-|>,head_length=6,head_width=3.5",
                color="0.2",
                linewidth=1.4,
            )
        )
        mid = (y0 + y1) / 2
        n = len(lines)
        for j, (text, layer) in enumerate(lines):
            face, edge, _ = LAYERS[layer]
            ax.text(
                x_arrow + 3.0,
                mid + (n - 1) * 1.35 - j * 2.7,
                text,
                ha="left",
                va="center",
                fontsize=7.8,
                family="monospace",
                bbox={"boxstyle": "round,pad=0.25", "facecolor": face, "edgecolor": edge, "linewidth": 0.6},
            )

    # reading a result back: the accessor asks the model that wrote it
    y_nc = centres[-1]
    ax.add_patch(
        FancyArrowPatch(
            (left + width + 0.8, y_nc),
            (left + width + 8.0, y_nc),
            arrowstyle="-|>,head_length=6,head_width=3.5",
            color="0.2",
            linewidth=1.4,
        )
    )
    for j, (text, layer) in enumerate(
        [
            ("sph1d.open_result -> ds.sph1d accessor", "core"),
            ("asks the result's model (sph1d_model):", "core"),
            ("norms, error_table, figure, analysis", "engine"),
        ]
    ):
        face, edge, _ = LAYERS[layer]
        ax.text(
            left + width + 9.0,
            y_nc + 2.7 - j * 2.7,
            text,
            ha="left",
            va="center",
            fontsize=7.8,
            family="monospace",
            bbox={"boxstyle": "round,pad=0.25", "facecolor": face, "edgecolor": edge, "linewidth": 0.6},
        )

    handles = [Patch(facecolor=f, edgecolor=e, label=label) for f, e, label in LAYERS.values()]
    fig.legend(handles=handles, loc="upper right", fontsize=8.2, frameon=False, bbox_to_anchor=(0.99, 0.995))
    return fig


def main() -> None:
    OUT.parent.mkdir(parents=True, exist_ok=True)
    draw().savefig(OUT, metadata={"Software": None})
    print(f"written {OUT.relative_to(Path.cwd()) if OUT.is_relative_to(Path.cwd()) else OUT}")


if __name__ == "__main__":
    main()
