site_name: quadsmc
site_description: Quadrotor trajectory tracking with global fast terminal sliding-mode control, in C++ with Python bindings and FMUs
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          # the installed package: the compiled module is inspected for its pybind11 docstrings
          options:
            show_source: false
            show_root_heading: true
            docstring_style: sphinx
            members_order: source
            show_signature_annotations: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Theory: theory.md
  - Design: design.md
  - Methods: methods.md
  - Reproducing the paper: paper.md
  - Writing scenarios: scenarios.md
  - Robustness studies: studies.md
  - Extending the study: extending.md
  - Formation flight: formation.md
  - FMUs in other tools:
      - Using the FMUs: fmu.md
      - Closed-loop FMU variables: fmu_closed_loop_variables.md
  - In RotorPy: rotorpy.md
  - Embedding in C and C++: embedding.md
  - Performance: performance.md
  - Guarantees: guarantees.md
  - Testing: testing.md
  - Python API: api.md
validation:
  links:
    not_found: warn
    anchors: warn
    unrecognized_links: warn
