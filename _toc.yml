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
  - file: book/09_region
  - file: book/10_sensitivity
  - file: book/11_actuators
  - file: book/12_comparison
  - file: book/13_repaired
  - file: book/14_velocity
  - file: book/15_conclusions
  - file: book/16_animation
  - file: book/17_tables
  - file: book/18_environment
  - file: book/references
