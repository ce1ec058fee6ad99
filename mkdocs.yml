# The uuvgen manual: `make docs` builds it into site/ (offline, warnings are errors).
site_name: uuvgen
site_description: High-fidelity UUV motion data from the LAAV motion model
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false        # site/guide/generate.html opens from disk, no web server needed
validation:                      # every broken link or anchor is a warning, so an error under --strict
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
exclude_docs: |
  make_figures.py

theme:
  name: material
  font: false                    # no web fonts: the site reads offline
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_submodules: true        # a package page lists every module in it, new ones too
            show_source: false
            show_root_heading: false
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            show_symbol_type_heading: true
            show_signature_annotations: true
            separate_signature: true

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - guide/index.md
      - Input files: guide/inputs.md
      - generate: guide/generate.md
      - Aiding sensors: guide/sensors.md
      - Route missions (plan): guide/plan.md
      - check: guide/check.md
      - navigate: guide/navigate.md
      - schema: guide/schema.md
      - import: guide/import.md
      - evaluate: guide/evaluate.md
      - segment: guide/segment.md
      - identify: guide/identify.md
      - export: guide/export.md
      - plot: guide/plot.md
      - info: guide/info.md
      - batch: guide/batch.md
      - The paper end to end: guide/walkthrough.md
  - The model:
      - model/index.md
      - Frames, signs, units: model/conventions.md
      - Reading the paper: model/paper.md
      - The PSINS-style baseline: model/psins.md
  - Artefacts: artefacts.md
  - Validation:
      - validation/index.md
      - Segmentation: validation/segment.md
      - Identification: validation/identify.md
      - The paper's Tables 4 and 5: validation/paper.md
  - Performance: performance.md
  - Exit codes and reliability: reliability.md
  - Development: development.md
  - API reference:
      - reference/index.md
      - uuvgen: reference/uuvgen.md
      - uuvgen.generate, uuvgen.check: reference/generate.md
      - uuvgen.config: reference/config.md
      - uuvgen.model: reference/model.md
      - uuvgen.nav: reference/nav.md
      - uuvgen.sensors: reference/sensors.md
      - uuvgen.navigate: reference/navigate.md
      - uuvgen.guidance: reference/guidance.md
      - uuvgen.segment: reference/segment.md
      - uuvgen.identify: reference/identify.md
      - uuvgen.evaluate: reference/evaluate.md
      - uuvgen.io: reference/io.md
      - uuvgen.plot: reference/plot.md
      - uuvgen.batch: reference/batch.md
