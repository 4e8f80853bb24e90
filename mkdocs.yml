# The documentation site: .venv/bin/mkdocs build --strict (CI), .venv/bin/mkdocs serve (live, on 127.0.0.1:8000).
# Needs the docs extra: pip install -e ".[docs]" (scripts/setup.sh installs it).
site_name: uavnav_mj
site_description: Safe, time-efficient quadrotor navigation benchmark on MuJoCo physics (MPTD3 + CLF-CBF-QP)
docs_dir: docs
site_dir: site

# docs/results/ holds the raw result files (JSON, JSONL, CSV, plain or gzipped; ~100 MB): the site
# leaves them out and keeps the Markdown tables. docs/ours.md is the research record's old place
# (now docs/research/).
exclude_docs: |
  /results/**/*.json
  /results/**/*.jsonl
  /results/**/*.csv
  /results/**/*.gz
  /results/**/.log-*
  /ours.md

theme:
  name: material
  features:
    - toc.integrate
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    primary: indigo

extra_css:
  - stylesheets/extra.css

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
      toc_depth: 3
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            # the docstrings' reST roles, simple tables and "::" as Markdown (scripts/griffe_rest.py)
            extensions:
              - scripts/griffe_rest.py:RestToMarkdown
            # no parser for sections: the docstrings are prose (their few "Args:" sections become
            # lists in the extension), and the Sphinx parser finds no :param: fields to read
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The worlds: worlds.md
  - The environment: environment.md
  - Safety filters: filters.md
  - Training: training.md
  - Benchmark and results: benchmark.md
  - The protocol (v1): protocol.md
  - Leaderboard: leaderboard.md
  - Submitting a method: submit.md
  - Stress: stress.md
  - Reproducing the paper: paper.md
  - Scale-out on Ray: scaleout.md
  - Performance: performance.md
  - Development: development.md
  - Maintained for reproducibility: reproducibility.md
  - API reference: api.md
  - Research record: research/index.md
  - Results index: results/index.md
