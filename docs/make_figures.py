"""Draw one figure of each kind from the shipped missions and a shipped trial (``make figures``).

    python docs/make_figures.py [OUT_DIR]        # default: docs/figures

Runs the commands a user would, in a scratch directory, and keeps only the images:

- ``table3``: ``uuvgen generate missions/table3.yaml --rate 10Hz``, then Figures 8, 9, 10;
- ``dive-climb`` (MEMS IMU, 200 Hz): the Allan deviation of its IMU errors against the spec;
- REMUS 100 trial G (the example trial logs: ``$UUVGEN_DATA``, else ``../shared/data`` beside
  the checkout, as the tests find them): ``import``, ``segment --plan`` (Figures 4-5),
  ``identify`` on the first 2000 s (Figure 7), then the paper's protocol with the
  lag-compensated plan: the rest of the trial re-created by ``generate`` with the identified
  vehicle, by the LAAV model and by the PSINS-style baseline, scored by ``evaluate``
  (Figure 11 with the Table 4 bands). Without the logs these figures are skipped, saying so.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _data_dir() -> Path | None:
    """The example trial logs: $UUVGEN_DATA, else ../shared/data beside the checkout, else
    /work/shared/data (as the tests find them, tests/helpers)."""
    for cand in (os.environ.get("UUVGEN_DATA"), ROOT.parent / "shared" / "data",
                 "/work/shared/data"):
        if cand and (Path(cand) / "remus100_trialG_1hz.csv").is_file():
            return Path(cand)
    return None


def uuvgen(*args, cwd: Path, check: bool = True) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "uuvgen", *map(str, args)]
    print("$ uuvgen", " ".join(map(str, args)), flush=True)
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if check and r.returncode != 0:
        sys.stderr.write(r.stderr)
        raise SystemExit(r.returncode)
    return r


def main(out: Path) -> None:
    out = out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="uuvgen-figures-"))
    made = []
    try:
        m = ROOT / "missions"
        uuvgen("generate", m / "table3.yaml", "-o", "table3.h5", "--rate", "10Hz", "-q", cwd=work)
        for kind, name in (("imu", "fig08-imu.png"), ("avp", "fig09-avp.png"),
                           ("position", "fig10-position.png")):
            uuvgen("plot", "table3.h5", "--kind", kind, "-o", out / name, "--force", "-q", cwd=work)
            made.append(name)
        uuvgen("generate", m / "dive-climb.yaml", "-o", "dive-climb.h5", "-q", cwd=work)
        uuvgen("plot", "dive-climb.h5", "--kind", "allan", "-o", out / "allan-dive-climb.png",
               "--force", "-q", cwd=work)
        made.append("allan-dive-climb.png")
        data = _data_dir()
        if data is None:
            print("example trial logs not found (set UUVGEN_DATA): Figures 4, 5, 7, 11 skipped")
        else:
            uuvgen("import", data / "remus100_trialG_1hz.csv", "--stern-sign", "-1",
                   "-o", "trial.h5", "-q", cwd=work)
            uuvgen("segment", "trial.h5", "-o", "segments.h5", "--plan", "plan.yaml", "-q", cwd=work)
            uuvgen("plot", "segments.h5", "-o", out / "fig04-05-segments.png", "--force", "-q",
                   cwd=work)
            made.append("fig04-05-segments.png")
            # The paper's protocol (docs/guide/walkthrough.md): identify on [0, 2000] s, re-create the
            # rest with the identified vehicle and with the PSINS-style baseline, score both.
            uuvgen("identify", "trial.h5", "--to", "2000", "-o", "vehicle.yaml", "--report",
                   "identify.h5", "-q", cwd=work)
            uuvgen("plot", "identify.h5", "-o", out / "fig07-identification.png", "--force", "-q",
                   cwd=work)
            made.append("fig07-identification.png")
            uuvgen("segment", "trial.h5", "--from", "2000", "-o", "test-seg.h5", "--plan",
                   "test-plan.yaml", "--vehicle", "vehicle.yaml", "-q", cwd=work)
            uuvgen("generate", "test-plan.yaml", "--vehicle", "vehicle.yaml", "-o", "laav.h5", "-q",
                   cwd=work)
            uuvgen("generate", "test-plan.yaml", "--vehicle", "vehicle.yaml", "--model", "psins",
                   "-o", "psins.h5", "-q", cwd=work)
            uuvgen("evaluate", "laav.h5", "psins.h5", "--reference", "trial.h5", "--from", "2000",
                   "-o", "eval.h5", "--json", cwd=work)
            uuvgen("plot", "eval.h5", "-o", out / "fig11-evaluation.png", "--force", "-q", cwd=work)
            made.append("fig11-evaluation.png")
            uuvgen("plot", "eval.h5", "--kind", "errors", "-o", out / "errors.png", "--force", "-q",
                   cwd=work)
            made.append("errors.png")
        print(f"{len(made)} figures in {out}: {', '.join(made)}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "figures")
