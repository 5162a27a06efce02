site_name: venosus
site_description: Biomechanics of fetal veins after Leinan (2012) - wall mechanics, 1D networks, lumped models and 3D CFD of the ductus venosus
docs_dir: docs
site_dir: site
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
exclude_docs: |
  /_hooks/
hooks:
  - docs/_hooks/sphinx_roles.py
theme:
  name: mkdocs
  navigation_depth: 3

nav:
  - Home: index.md
  - User guide:
      - Python API: guide/python-api.md
      - Examples (notebooks): guide/examples.md
      - Wall mechanics and fitting: wall.md
      - 1D networks: oned.md
      - Lumped blocks: lumped.md
      - Fetal model: fetal.md
      - Fetal sweeps: fetal_sweep.md
      - Fetal run outputs: fetal_report.md
      - Clinical indices and Doppler: doppler.md
      - 3D DV bifurcation: threed.md
      - Partitioned FSI coupling: coupling.md
  - API reference:
      - Overview: api/index.md
      - venosus.units: api/units.md
      - venosus.errors: api/errors.md
      - venosus.runtime: api/runtime.md
      - venosus.io: api/io.md
      - venosus.thesis: api/thesis.md
      - venosus.lumped: api/lumped.md
      - venosus.clinical: api/clinical.md
      - venosus.wall: api/wall.md
      - venosus.fitting: api/fitting.md
      - venosus.oned: api/oned.md
      - venosus.threed: api/threed.md
      - venosus.coupling: api/coupling.md
      - venosus.fetal: api/fetal.md
      - venosus.sweep: api/sweep.md
      - venosus.report: api/report.md
      - venosus.cli: api/cli.md
  - Development:
      - 3D development log: dev/threed-log.md
      - Changelog: changelog.md

markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_submodules: true
            show_root_heading: true
            show_root_full_path: true
            show_object_full_path: false
            show_symbol_type_heading: true
            show_signature_annotations: false
            members_order: source
            heading_level: 2
            filters: ["!^_"]
            merge_init_into_class: true
