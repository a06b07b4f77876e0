"""Studies: the loops over runs that the book's chapters show, one small module per idea.

Each function here runs the solver several times and returns plain numbers (dicts of floats
and arrays) that a chapter renders and a test checks; nothing here draws or prints.

- :mod:`.paper_step`: the paper's step as printed against the book's step (event
  corrections on/off): convergence orders and the share of steps whose loop iterates.
- :mod:`.gn22_claims`: the base scheme's order, stability and energy behaviour.
- :mod:`.verification_runs`: the verification chapter's families of runs (impacts, bars,
  ramps).
- :mod:`.multi_contact_runs`: the multi-contact section's convergence studies (wedge, frame,
  slope).
- :mod:`.ukp_runs`: the UKP chapter's Fig. 2 runs, scene timings, a resolution check.
- :mod:`.vibromotor_runs`: the vibromotor chapter's integrator maps, model comparison and
  widget timing.
- :mod:`.speed_timing`: the speed chapter's timed subset of the work-precision benchmark and
  the conclusions written from it.
- :mod:`.big_models`: set-up, cost per DOF and step, and peak memory of the sparse bar from 1
  to 10^5 DOF, saving every step or less; a fresh interpreter's first call.
- :mod:`.friction_law_steps`: the friction chapter's one-block steppers of law (3') and the
  prescribed-slip cycles of law (6).
- :mod:`.ukp_breakdown`: the UKP's breakdown threshold in gamma (scan and bisection).
- :mod:`.progress`: when a study shows a progress bar (never in the static book build); the
  scenes take a plain flag.
- :mod:`.stability_maps`: the energy-growth experiments of the method families.
"""
