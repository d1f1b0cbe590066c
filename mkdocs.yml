# The docs site: `mkdocs build --strict` (warnings are errors; .ci/run), `mkdocs serve` to read it locally.
# Generated pages (robots, CLI reference, API reference) come from tools/docs_hooks.py at build time.
# Equations are plain Unicode text (docs/math.md writes them so), so no MathJax and no CDN is needed;
# the theme's web fonts are off (font: false), the site works offline.
site_name: mobile-envs
site_description: Gymnasium environments for benchmarking mobile-robot controllers
docs_dir: docs
site_dir: site
use_directory_urls: false
strict: true

theme:
  name: material
  font: false
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
  palette:
    primary: indigo

extra_css:
  - stylesheets/extra.css

hooks:
  - tools/docs_hooks.py

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: true
            separate_signature: true

markdown_extensions:
  - tables
  - admonition
  - attr_list
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: [.]
      check_paths: true

not_in_nav: |
  /reproduction.md

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Robots: robots/index.md
  - The equations: math.md
  - Results:
      - Benchmark: benchmark.md
      - Benchmark tables: benchmark/leaderboard.md
      - Robustness: robustness.md
      - Robustness tables: robustness/robustness.md
      - The report's claims: report.md
      - Env speed: speed.md
  - Guides:
      - Controllers: controllers.md
      - JAX env: jax.md
      - Training PPO: training.md
      - Training on the JAX env: jax-training.md
      - Tuning the laws: tuning.md
      - Running on Ray: ray.md
  - CLI reference: cli.md
  - API reference: api/index.md
  - Changelog: changelog.md
