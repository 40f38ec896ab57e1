# Table of contents: https://jupyterbook.org/en/stable/structure/toc.html
format: jb-book
root: book/index
parts:
  - caption: Front matter
    chapters:
      - file: book/preface
      - file: book/notation
      - file: book/glossary
  - caption: The thesis
    chapters:
      - file: book/ch1_introduction
      - file: book/ch2_1_geometry
      - file: book/ch2_2_methods
      - file: book/ch2_3_errors
      - file: book/ch2_4_experiments
      - file: book/ch3_constraints
      - file: book/ch4_1_percepts
      - file: book/ch4_2_algorithms
      - file: book/ch4_3_experiments
      - file: book/ch5_further_work
  - caption: Appendices
    chapters:
      - file: book/appendix_a
      - file: book/appendix_b
  - caption: Exercises
    chapters:
      - file: exercises/index
      - file: exercises/ex_2_1_geometry
      - file: exercises/ex_2_2_methods
      - file: exercises/ex_2_3_errors
      - file: exercises/ex_2_4_experiments
      - file: exercises/ex_3_constraints
      - file: exercises/ex_4_1_percepts
      - file: exercises/ex_4_2_algorithms
      - file: exercises/ex_4_3_experiments
      - file: exercises/ex_a_foundations
  - caption: The library
    chapters:
      - file: book/quickstart
      - file: book/package
      - file: book/api/index
        sections:
          - file: book/api/core
          - file: book/api/vision
          - file: book/api/constraints
          - file: book/api/localization
          - file: book/api/simulation
          - file: book/api/further
          - file: book/api/plotting
          - file: book/api/book
  - caption: Back matter
    chapters:
      - file: book/errata
      - file: book/bibliography
