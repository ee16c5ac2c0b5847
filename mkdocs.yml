# The documentation site: `pip install -e ".[docs]"`, then `mkdocs serve` (or
# `mkdocs build --strict`, which tests/test_docs.py runs). Pages are in docs/; docs/results/
# and docs/img/ are command outputs (see docs/development.md) and are only linked to.
site_name: MonopileCMG
site_description: >-
  A gyroscopically stabilized monopile hanging in the waves: nonlinear simulator, Gymnasium
  environments, classical and learned gimbal controllers, and the studies built on them.
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: blue grey
      toggle: {icon: material/brightness-7, name: dark mode}
    - scheme: slate
      primary: blue grey
      toggle: {icon: material/brightness-4, name: light mode}

hooks:
  - docs/hooks/roles.py

# every link between pages, to an image or to an anchor must resolve (strict turns these
# warnings into errors)
validation:
  omitted_files: info        # e.g. a results report that a command adds before its nav entry
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

exclude_docs: |
  hooks/

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: [!relative $config_dir]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          # the repository's agents/ folder installs as gyro_env.agents: its modules are
          # read from "agents" and shown under their installed name (docs/api/agents.md)
          paths: ["."]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: false
            separate_signature: true
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The model: model.md
  - Environments:
      - envs/index.md
      - MonopileCMG-v1: envs/monopile-cmg-v1.md
      - MonopileCMG-v0: envs/monopile-cmg-v0.md
      - MonopileCMG3D-v0: envs/monopile-cmg3d-v0.md
      - MonopileCMGFloating-v0: envs/monopile-cmgfloating-v0.md
  - Controllers and agents:
      - Baselines, agents, training: controllers.md
      - Baselines versus agents: evaluation.md
      - The clairvoyant bound: bound.md
      - "Learning: what works": learning.md
  - The fair benchmark: benchmark.md
  - Studies:
      - Thesis reproduction: studies/thesis.md
      - Workability and sizing: studies/workability.md
      - Operability: studies/operability.md
      - Three dimensions: studies/3d.md
      - The installation vessel: vessel.md
  - Results:
      - results-overview.md
      - "Thesis experiment, physical lever": results/thesis/summary.md
      - "Thesis experiment, thesis' model": results/thesis_reference_point/summary.md
      - "Evaluation: PPO agent, thesis CMG": results/eval_thesis_cmg/report.md
      - "Evaluation: the MPC's student": results/eval_mpc_student_thesis_cmg/report.md
      - "Evaluation: baselines, physical lever": results/eval_baselines_physical/report.md
      - "Evaluation: 3x CMG": results/eval_3x_cmg/report.md
      - "Fair benchmark": results/fair_benchmark/report.md
      - "Workability and sizing": results/workability/workability.md
      - "Wave prediction (radar, buoys)": results/prediction/report.md
      - "Operability, North Sea": results/operability/report.md
      - "Operability, northern North Sea (Haver & Nyhus)": results/operability_northern_north_sea/report.md
      - "3-D study": results/study3d/report.md
  - API reference:
      - api/index.md
      - Simulator: api/simulator.md
      - Environments: api/envs.md
      - Runs and the bound: api/runs.md
      - gyro_env.agents: api/agents.md
  - Development: development.md
  - Changelog: changelog.md
