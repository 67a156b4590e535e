site_name: crane-cosim
site_description: 3D overhead crane control (Khatamianfar & Savkin 2019) as FMI 2.0 co-simulation FMUs
repo_url: https://github.com/crane-cosim/crane-cosim
edit_uri: edit/main/docs/
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

nav:
  - Home: index.md
  - Using it:
      - The command line: cli.md
      - Scenario files: scenarios.md
      - Results against the paper: results.md
      - Anti-sway strategies: strategies.md
      - Monte Carlo sweeps: sweeps.md
      - Other FMI tools: interop.md
  - Components:
      - The contract: contract.md
      - Writing a component: components.md
      - pythonfmu notes: pythonfmu.md
  - The FMUs:
      - CranePlant: plant.md
      - CraneController: controller.md
      - CranePlanner: planner.md
      - CraneShaperPlanner: shaper-planner.md
      - CraneLqrController: lqr-controller.md
      - The paper's equations in the code: equations.md
  - The code:
      - Architecture: architecture.md
      - Python API: api.md
      - Development and tests: testing.md
      - Speed: speed.md

# every page must be in the nav, every link and anchor must resolve
validation:
  omitted_files: warn
  not_found: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
  - pymdownx.tasklist:
      custom_checkbox: true

# the pages write their equations as $...$ and $$...$$ (arithmatex marks them, MathJax renders them)
extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
