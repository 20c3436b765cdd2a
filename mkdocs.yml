site_name: lfd_sim
site_description: A testbed for learning from demonstration with Gaussian processes, on a simulated Katana arm in MuJoCo
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            show_root_heading: true
            heading_level: 3
            members_order: source
            docstring_style: google
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]
markdown_extensions:
  - admonition
  - tables
  - attr_list
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:  # a task's page is written in its package (lfd_sim/tasks/<task>/page.md)
      base_path: [.]
      check_paths: true
not_in_nav: |
  figures/*.md
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - Evaluate your own method: tutorials/your-method.md
      - Add a task: tutorials/add-a-task.md
      - Export to LeRobot and robomimic: tutorials/export.md
  - Tasks:
      - The task suite: tasks/index.md
      - Figure eight: tasks/figure-eight.md
      - Grasp and empty: tasks/grasp-empty.md
      - LASA writing: tasks/lasa-writing.md
      - Pick and place: tasks/pick-place.md
      - Peg in hole: tasks/peg-in-hole.md
      - Two cups: tasks/two-cups.md
  - How-to:
      - Bring your own method: how-to/plug-in.md
      - Replay a trial, read the report: how-to/replay.md
  - Results:
      - The thesis's experiments: results/experiments.md
      - Methods compared: results/methods.md
      - Behaviour cloning (robomimic): results/behaviour-cloning.md
      - Action chunking (LeRobot ACT, Diffusion Policy): results/action-chunking.md
      - A visuomotor learner (ACT on pictures): results/visuomotor.md
      - How much data each method needs: results/data-efficiency.md
      - Which conditions tell methods apart: results/discrimination.md
      - Verdicts over demonstration sets: results/verdicts.md
      - Benchmarks: results/benchmarks.md
  - Topics:
      - Conditions that discriminate: topics/conditions.md
      - Bands that hold: topics/bands.md
      - "Levels, teachers and stricter success": topics/levels.md
      - "GP methods: noise, bands, LASA": topics/gp-methods.md
      - "Environments, exports, states, the report": topics/environments.md
  - Reference:
      - Conventions: reference/conventions.md
      - The tasks as environments: reference/environments.md
      - Cameras: reference/cameras.md
      - Dataset formats: reference/datasets.md
      - The demonstrations file: reference/demonstrations-file.md
      - Reliability: reference/reliability.md
      - Repository layout and dependencies: reference/layout.md
      - API: reference/api.md
