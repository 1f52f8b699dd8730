site_name: coroboree
site_description: Social learning of gaits in robot ecosystems (CPG robots in MuJoCo) — the coro orchestrator
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true

validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

nav:
  - Home: index.md
  - Getting started:
      - Install and first run: getting-started.md
      - The study's data: study-data.md
      - Configs: configs.md
  - Commands:
      - Commands in detail: usage.md
      - Command reference: commands.md
  - The method:
      - The method and its choices: method.md
      - Equations and constants: equations.md
      - Bodies and calibration: calibration.md
      - Faster physics: physics.md
      - Why learners entrain less at 15 ms: timestep.md
      - What makes a good teacher: teachers.md
      - "Culture: chains and societies": culture.md
      - "Keeping what was learned: learned-stage variants": keeping.md
      - Learning from sound: sound.md
  - Scale:
      - Benchmarks and the paper's scale: benchmarks.md
      - Running on a cluster: cluster.md
      - Running on a Slurm cluster: slurm.md
  - The store:
      - The store and its jobs: store.md
      - SQL over the store: sql.md
  - Development:
      - Architecture: architecture.md
      - Testing and the regression check: testing.md

extra_css:
  - stylesheets/extra.css
