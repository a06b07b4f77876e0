# Table of contents, in reading order: the derivations come before the verification that
# uses them. Numbered, so chapters, sections, equations and figures carry numbers (3.2).
# Add a chapter with one line under `chapters:`:
#   - file: book/my_chapter        (no extension; .ipynb or .md)
format: jb-book
root: book/intro
options:
  numbered: true
chapters:
  - file: book/notation
  - file: book/gn22_derived
  - file: book/friction_laws
  - file: book/verification
    sections:
      - file: book/multi_contact
  - file: book/eddy_current_losses
  - file: book/ukp
  - file: book/vibromotor
  - file: book/speed_accuracy
  - file: book/verdicts
  - file: book/references
