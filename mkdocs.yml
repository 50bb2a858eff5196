site_name: geosem_jax
site_description: Semantically checked, differentiable and fast rigid-body geometry in JAX
repo_name: geosem_jax
docs_dir: docs
exclude_docs: |
  hooks/
hooks:
  - docs/hooks/reference.py
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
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
            show_root_heading: true
            show_root_full_path: false
            show_source: false
            members_order: source
            filters: ["!^_"]
            heading_level: 3
            separate_signature: true
            show_signature_annotations: false
nav:
  - Home: index.md
  - Quick start: quickstart.md
  - The paper's four use cases: use_cases.md
  - Conventions: conventions.md
  - Kinematics: kinematics.md
  - Frame graph: frame_graph.md
  - Solvers: solvers.md
  - Collision: collision.md
  - Interop: interop.md
  - Scale: scale.md
  - API reference: reference/geosem_jax.md  # replaced by docs/hooks/reference.py
