site_name: sphframe
site_description: "Weakly-compressible SPH for coastal engineering: waves, breaking, run-up and overtopping"
docs_dir: docs
strict: true
exclude_docs: |
  _hooks/
hooks:
  - docs/_hooks/reference.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.suggest
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: sphinx
            show_source: false
            show_signature_annotations: true
            separate_signature: false
            merge_init_into_class: true
            members_order: source
            filters: ["!^_"]
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - How-to guides:
      - Seawall overtopping: howto/seawall.md
      - An irregular sea on a dike: irregular.md
      - Sweeps and convergence studies: sweeps.md
      - Running sweeps on a cluster: howto/cluster.md
      - Resuming a run: howto/resume.md
      - Writing a plugin: plugins.md
  - Reference:
      - Command line: reference/cli.md
      - Experiment schema: reference/schema.md
      - Plugin families: reference/plugins.md
      - Python API: reference/api.md
      - The run file: output.md
  - Explanation:
      - Physics and its options: explanation/physics.md
      - Validation summary: explanation/validation.md
      - Performance summary: explanation/performance.md
      - Stability and early warnings: stability.md
      - Architecture: architecture.md
  - Records:
      - records/index.md
      - Validation records: records/validation.md
      - Performance records: records/performance.md
