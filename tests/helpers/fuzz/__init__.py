"""The CLI fuzzer (issue 10, "Reliability at every edge").

* ``harness``: a fork server that runs ``uuvgen.cli.app:main`` in forked children and judges
  each run against the README's promises (classes in ``harness.CLASSES``).
* ``mutate``: the reliability review's base files and seeded mutators (YAML structural and
  text, trial CSV, HDF5).
* ``campaign``: case (seed, index) -> files + command, and the campaign loop.

A seeded mutator rather than hypothesis: every case must be a plain (seed, index) reproducer
that ``benchmarks/fuzz_campaign.py --seed S --only I --keep`` rebuilds in a folder, the
mutations are domain ones (YAML nesting, pint power towers, HDF5 datasets of the wrong
shape) that strategies would only wrap, each run is a forked process with a 20-s limit, for
which shrinking and hypothesis's per-example health checks are a poor fit, and it needs no
new dependency.
"""
