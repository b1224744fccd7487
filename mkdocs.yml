site_name: granshear
site_description: Rapid granular shear flows of inelastic disks in a sliding periodic cell
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  font: false          # no web fonts fetched at build or view time: the build runs offline
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.highlight

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            extensions: [docs/hooks/griffe_roles.py:SphinxRoles]
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details

validation:
  omitted_files: info
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

exclude_docs: |
  scripts/
  hooks/
  size_study/part*/
  stability/onset_study/part*/
  accuracy/correction_study.*
  dense_inelastic/*.json
  dense_inelastic/*.txt
  dense_inelastic/*.py

nav:
  - Home: index.md
  - Getting started: getting_started.md
  - The physics in brief: physics.md
  - Strategies:
      - strategies/index.md
      - Overlap (classic and contact-time): strategies/overlap.md
      - Soft disks: strategies/soft.md
      - Event-driven: strategies/event.md
  - Measurements:
      - measurements/index.md
      - Stress: measurements/stress.md
      - Spectrum: measurements/spectrum.md
      - Pair correlation: measurements/pair_correlation.md
      - Velocity distribution: measurements/velocity_distribution.md
      - Snapshots: measurements/snapshots.md
      - Collisions: measurements/collisions.md
      - Profile: measurements/profile.md
      - Trajectory: measurements/trajectory.md
  - Accuracy:
      - What accuracy costs: accuracy.md
      - The contact-time correction: accuracy/correction.md
      - Dense inelastic flows: dense_inelastic.md
  - Validations: validation.md
  - Kinetic theory: theory.md
  - Stability:
      - stability.md
      - The finer study's report: stability/onset_study/report.md
  - Size study:
      - size_study.md
      - Report: size_study/report.md
  - Sweeps and stores: sweeps.md
  - Command line: cli.md
  - Performance: performance.md
  - API reference:
      - reference/index.md
      - Running: reference/run.md
      - Scene, contact laws, sizes: reference/scene.md
      - Result: reference/result.md
      - Measurements: reference/measure.md
      - Accuracy cost and advisor: reference/accuracy.md
      - Sweeps and stores: reference/sweep.md
      - Size study and bands: reference/study.md
      - Theory and stability: reference/theory.md
      - Trajectories and plots: reference/trajectory.md
      - Errors: reference/errors.md
  - Contributing to the docs: contributing.md
