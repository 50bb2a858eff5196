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
            inherited_members: true
            force_inspection: true
            relative_crossrefs: true
            scoped_crossrefs: true
            filters: ["!^_"]
            heading_level: 3
            separate_signature: true
            show_signature_annotations: false
nav:
  - Home: index.md
  - Quick start: quickstart.md
  - Which call for which job: which_call.md
  - The paper's four use cases: use_cases.md
  - Conventions: conventions.md
  - Conventions and decisions in full: design_notes.md
  - Kinematics: kinematics.md
  - Full-tree kinematics: trees.md
  - MJCF and configuration spaces: mjcf.md
  - Frame graph: frame_graph.md
  - Velocities and forces: velocities.md
  - Solvers: solvers.md
  - Collision: collision.md
  - Interop: interop.md
  - Scale: scale.md
  - Inputs, precision and errors: inputs_and_precision.md
  - Testing: testing.md
  - API reference: reference/geosem_jax.md  # replaced by docs/hooks/reference.py
