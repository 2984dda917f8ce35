# The documentation site of the SIL bench: `tools/with-env.sh mkdocs build --strict` (or `serve`).
# tests/unit/test_docs.py builds it with --strict in `make test`, and runs the tutorials' and
# how-tos' code blocks. Pages are arranged per Diataxis: tutorials, how-to guides, reference,
# explanation. Every path here is relative to this file.
site_name: AUV roll/pitch stabilisation SIL bench
site_description: A ROS 2 software-in-the-loop bench for roll and pitch stabilisation of NPS AUV II near the surface
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false

theme:
  name: material
  font: false            # no web fonts from a CDN: the site works offline
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.suggest
  palette:
    scheme: default
    primary: indigo

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: [.]
      check_paths: true

hooks:
  - tools/mkdocs_hooks.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          # The packages' source folders (each holds its package folder), so the API
          # reference reads the sources without an installed workspace.
          paths: [auv_core, auv_bag, auv_io, auv_waves, auv_plant, auv_controller, auv_recorder, auv_sil]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

not_in_nav: |
  /img/*

nav:
  - Home: index.md
  - Tutorials:
      - tutorials/index.md
      - Your first run: tutorials/first-run.md
      - Your first control law: tutorials/first-law.md
  - How-to guides:
      - how-to/index.md
      - Add a control law: how-to/add-a-law.md
      - Drive a real vehicle: how-to/drive-a-real-vehicle.md
      - Run a sweep on a cluster: how-to/sweep-on-a-cluster.md
      - Secure a cluster (TLS): how-to/secure-a-cluster.md
      - Watch a run live: how-to/watch-live.md
      - Replay a bag: how-to/replay-a-bag.md
  - Reference:
      - reference/index.md
      - Python API: reference/api.md
      - Command line (sil): reference/cli.md
      - Scenario: reference/scenario.md
      - Parameters: reference/parameters.md
      - Topics: reference/topics.md
      - The node graph and lockstep contract: reference/graph.md
      - Which live viewers connect: reference/live-viewers.md
      - Bag format: reference/bags.md
      - Conventions: reference/conventions.md
      - Faults and bad input: reference/faults.md
  - Explanation:
      - explanation/index.md
      - Architecture of the packages: explanation/architecture.md
      - The model: explanation/model.md
      - Results: explanation/results.md
      - Verification: explanation/verification.md
      - Statistics, plots and replay: explanation/analysis.md
      - Controller findings: explanation/controller_findings.md
      - The realistic vehicle: explanation/realistic-vehicle.md
      - The 6-DOF NPS AUV II plant: explanation/sixdof.md
      - The wave-free law (observer_smc): explanation/observer_smc.md
      - Realism sensitivity: explanation/sensitivity.md
      - Performance bounds: explanation/bounds.md
      - Reference laws (lqg, mpc): explanation/reference_laws.md
      - Leaderboard: explanation/leaderboard.md
      - Performance: explanation/performance.md
  - Changelog: changelog.md
