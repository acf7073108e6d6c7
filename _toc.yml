format: jb-book
root: book/index
options:
  numbered: true
chapters:
  - file: book/01_introduction
  - file: book/02_model
  - file: book/03_surfaces
  - file: book/04_theorem1
  - file: book/05_heading
  - file: book/06_scenarios
  - file: book/07_reproducibility
  - file: book/08_beyond
  - file: book/10_region
  - file: book/13_sensitivity
  - file: book/14_actuators
  - file: book/15_comparison
  - file: book/16_repaired
  - file: book/12_animation
  - file: book/11_tables
  - file: book/09_environment
  - file: book/references
