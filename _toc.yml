format: jb-book
root: book/intro
parts:
  - caption: The problem
    chapters:
      - file: book/notation
      - file: book/model
  - caption: Back matter
    chapters:
      - file: book/references
