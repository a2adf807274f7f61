format: jb-book
root: book/intro
parts:
  - caption: The problem
    chapters:
      - file: book/notation
      - file: book/model
      - file: book/derivation
  - caption: The claims, tested
    chapters:
      - file: book/observability
      - file: book/conditioning
      - file: book/kalman
      - file: book/kalman_explorers
      - file: book/real_ins
      - file: book/studies
      - file: book/report
  - caption: Back matter
    chapters:
      - file: book/glossary
      - file: book/api
      - file: book/references
