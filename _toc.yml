# Table of contents. Add a chapter with one line under `chapters:`:
#   - file: book/my_chapter        (no extension; .ipynb or .md)
format: jb-book
root: book/intro
chapters:
  - file: book/verification
  - file: book/gn22_derived
  - file: book/friction_laws
  - file: book/eddy_current_losses
  - file: book/ukp
  - file: book/vibromotor
  - file: book/speed_accuracy
