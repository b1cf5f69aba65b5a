# The documentation site: `pip install -e ".[docs]"`, then `mkdocs serve` (or `mkdocs build --strict`).
# Building executes docs/tutorial.ipynb, so a broken notebook, link or reference fails the build.
site_name: sph1d
site_description: One-dimensional Smoothed Particle Hydrodynamics checked against exact solutions
docs_dir: docs
site_dir: site
# page.html rather than page/index.html, so a built site/ can also be opened from disk
use_directory_urls: false
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      toggle:
        icon: material/brightness-7
        name: Dark mode
    - scheme: slate
      toggle:
        icon: material/brightness-4
        name: Light mode

# a link to a missing page or anchor is a warning, and --strict makes every warning an error
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

exclude_docs: |
  __pycache__/
  /api/griffe_rest.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details
  # maths: $...$ inline, $$...$$ on its own lines, typeset by MathJax (mkdocs-material's setup)
  - pymdownx.arithmatex:
      generic: true

extra_javascript:
  - javascripts/mathjax.js
  - https://unpkg.com/mathjax@3/es5/tex-mml-chtml.js

extra_css:
  - stylesheets/extra.css

plugins:
  - search
  - mkdocs-jupyter:
      include: ["*.ipynb"]  # not docs/make_validation.py, which is a script
      execute: true
      cache: false  # its cache key ignores the sph1d code: always execute against the code as it is
      allow_errors: false
      include_source: true
      ignore_h1_titles: true
      # the notebook has no maths of its own; without this it loads MathJax 2, which clashes
      # with the site's MathJax 3 (mkdocs.yml extra_javascript): load the site's config instead
      custom_mathjax_url: javascripts/mathjax.js
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          options:
            # the docstrings' reST roles, tables and doctests, rewritten as Markdown for the site
            extensions:
              - docs/api/griffe_rest.py:RestMarkup
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            # signatures on their own, formatted by ruff (the docs extra installs it) to the column,
            # each annotation a link to its type's page
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            line_length: 80
            modernize_annotations: true
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            heading_level: 1  # the module is the page's title

nav:
  - Home: index.md
  - User guide: user-guide.md
  - Tutorial: tutorial.ipynb
  - Gallery: gallery.md
  - Architecture: architecture.md
  - Numerics: numerics.md
  - Components: components.md
  - Kernels: kernels.md
  - Validation: validation.md
  - Performance: performance.md
  - Sweeps: sweeps.md
  - Gas dynamics: gas_dynamics.md
  - Magnetohydrodynamics: mhd.md
  - Shallow water: shallow_water.md
  - Dust and gas: dust.md
  - Results: results.md
  - Plugins: plugins.md
  - API reference:
      - api/index.md
      - Core:
          - sph1d.runner: api/runner.md
          - sph1d.case: api/case.md
          - sph1d.schema: api/schema.md
          - sph1d.model: api/model.md
          - sph1d.system: api/system.md
          - sph1d.results: api/results.md
          - sph1d.animation: api/animation.md
          - sph1d.restart: api/restart.md
          - sph1d.cost: api/cost.md
          - sph1d.signals: api/signals.md
          - sph1d.sweep: api/sweep.md
          - sph1d.registry: api/registry.md
          - sph1d.engine: api/engine.md
          - sph1d.kernels: api/kernels.md
          - sph1d.integrators: api/integrators.md
      - Fixed particles:
          - sph1d.fixed.operators: api/fixed/operators.md
          - sph1d.fixed.physics: api/fixed/physics.md
          - sph1d.fixed.transport: api/fixed/transport.md
          - sph1d.fixed.boundaries: api/fixed/boundaries.md
          - sph1d.fixed.laplacians: api/fixed/laplacians.md
      - Moving particles:
          - sph1d.moving: api/moving/index.md
          - sph1d.moving.physics: api/moving/physics.md
          - sph1d.moving.species.model: api/moving/species_model.md
          - sph1d.moving.species.interactions: api/moving/species_interactions.md
          - sph1d.moving.species.loop: api/moving/species_loop.md
          - sph1d.moving.dust.exact: api/moving/dust_exact.md
          - sph1d.moving.gas.riemann: api/moving/gas_riemann.md
          - sph1d.moving.gas.eos: api/moving/gas_eos.md
          - sph1d.moving.gas.gsph: api/moving/gas_gsph.md
          - sph1d.moving.gas.switches: api/moving/gas_switches.md
          - sph1d.moving.gas.solvers: api/moving/gas_solvers.md
          - sph1d.moving.gas.godunov: api/moving/gas_godunov.md
          - sph1d.moving.mhd.physics: api/moving/mhd_physics.md
          - sph1d.moving.mhd.dissipation: api/moving/mhd_dissipation.md
          - sph1d.moving.mhd.problems: api/moving/mhd_problems.md
          - sph1d.moving.mhd.hlld: api/moving/mhd_hlld.md
