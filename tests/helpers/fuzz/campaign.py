"""The seeded fuzz campaign: build case ``i`` of seed ``s``, run it in the fork server, judge it.

Classes of case (the review's §1-§3):

* ``yaml/<file>``: ``generate mission.yaml -o existing.h5 --force -q`` (``--model psins`` in
  15 %, ``--json`` in 10 %) with one of mission/vehicle/IMU mutated, structurally (70 %) or
  as text (30 %); the directory also holds a valid ``existing.h5`` that a failure must not
  change.
* ``csv/import``: ``import trial.csv -o existing.h5 --force`` (``--json`` in 30 %) with a
  mutated trial log (the first 300 rows of REMUS 100 trial G at 1 Hz); when it imports, the
  later commands run on the result too (``csv/<command>``), always for the mutations of the
  time axis and of magnitudes, else in 30 % of cases.
* ``h5/<form>``: one of 12 command forms given a mutated artefact (a generated run, an
  imported trial, a segments or an evaluation artefact).

A case is a pure function of (seed, index): ``python benchmarks/fuzz_campaign.py --seed S
--only I`` rebuilds and reruns one.
"""

from __future__ import annotations

import random
import shutil
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from . import harness as h
from . import mutate as m

TRIAL_ROWS = 300
KINDS = (("yaml", 0.55), ("csv", 0.2), ("h5", 0.25))

# identify in the campaign: a small optimiser, so a case costs a fraction of a second
IDENTIFY_FAST = ["--population", "8", "--generations", "3"]


@dataclass
class Assets:
    """The valid inputs every case starts from, made once per campaign."""

    root: Path
    data: Path | None
    files: dict[str, Path] = field(default_factory=dict)

    @property
    def has_trial(self) -> bool:
        return "trial.h5" in self.files


def make_assets(root: Path, data: Path | None) -> Assets:
    root.mkdir(parents=True, exist_ok=True)
    a = Assets(root, data)
    for which, name in m.FILES.items():
        (root / name).write_text(m.dump(m.BASES[which]))
    steps: list[tuple[list[str], str]] = [
        (["generate", "mission.yaml", "-o", "run.h5", "--force", "-q"], "run.h5")]
    if data is not None and (data / "remus100_trialG_1hz.csv").is_file():
        lines = (data / "remus100_trialG_1hz.csv").read_text().splitlines()[: TRIAL_ROWS + 1]
        (root / "trial.csv").write_text("\n".join(lines) + "\n")
        a.files["trial.csv"] = root / "trial.csv"
        steps += [
            (["import", "trial.csv", "-o", "trial.h5", "--force", "-q"], "trial.h5"),
            (["segment", "trial.h5", "-o", "seg.h5", "--force", "-q"], "seg.h5"),
            (["evaluate", "run.h5", "--reference", "trial.h5", "-o", "eval.h5", "--force"], "eval.h5"),
        ]
    for argv, out in steps:
        o = h.run(argv, root, timeout=120)
        if o.rc != 0:
            raise RuntimeError(f"fuzz assets: uuvgen {' '.join(argv)} failed: {o.status}: {o.stderr[-500:]}")
        a.files[out] = root / out
    return a


def _copy(assets: Assets, names, into: Path) -> None:
    for n in names:
        shutil.copy2(assets.root / n, into / n)


def _choose_kind(rng: random.Random, assets: Assets) -> str:
    kinds = [(k, w) for k, w in KINDS if k == "yaml" or assets.has_trial]
    total = sum(w for _, w in kinds)
    x = rng.random() * total
    for k, w in kinds:
        x -= w
        if x <= 0:
            return k
    return kinds[-1][0]


@dataclass
class Planned:
    case: h.Case
    followups: list[h.Case] = field(default_factory=list)


def plan_case(seed: int, index: int, assets: Assets, case_dir: Path) -> Planned:
    """Write case ``index``'s files into ``case_dir`` and return what to run there."""
    rng = random.Random(f"{seed}:{index}")
    kind = _choose_kind(rng, assets)
    cid = f"{seed}:{index}"
    if kind == "yaml":
        return Planned(_yaml_case(rng, cid, assets, case_dir))
    if kind == "csv":
        return _csv_case(rng, cid, assets, case_dir)
    return Planned(_h5_case(rng, cid, assets, case_dir))


def _yaml_case(rng, cid, assets, d: Path) -> h.Case:
    which = rng.choice(["mission"] * 45 + ["vehicle"] * 28 + ["imu"] * 27)
    _copy(assets, ["mission.yaml", "vehicle.yaml", "imu.yaml"], d)
    shutil.copy2(assets.root / "run.h5", d / "existing.h5")
    if rng.random() < 0.7:
        doc, descs, setups = m.structural(rng, which)
        text = m.dump(doc)
        (d / m.FILES[which]).write_text(text, encoding="utf-8", errors="surrogatepass")
        if "special-paths" in setups:
            m.special_paths(d)
        desc = "; ".join(descs)
    else:
        raw, desc = m.text(rng, which)
        (d / m.FILES[which]).write_bytes(raw)
    argv = ["generate", "mission.yaml", "-o", "existing.h5", "--force"]
    r = rng.random()
    if r < 0.15:
        argv += ["--model", "psins"]
    if rng.random() < 0.1:
        argv.append("--json")
    else:
        argv.append("-q")
    return h.Case(cid, f"yaml/{which}", f"{which}.yaml: {desc}", argv, outputs=["existing.h5"])


FOLLOWUPS = {
    "segment": (["segment", "existing.h5", "--json"], []),
    "identify": (["identify", "existing.h5", "-o", "v.yaml", "-q", *IDENTIFY_FAST], ["v.yaml"]),
    "evaluate": (["evaluate", "existing.h5", "--reference", "existing.h5", "--json"], []),
    "info": (["info", "existing.h5", "--json"], []),
    "export": (["export", "existing.h5", "-f", "tum", "-o", "x.tum", "-q"], ["x.tum"]),
    "check": (["check", "existing.h5"], []),
}


def _csv_case(rng, cid, assets, d: Path) -> Planned:
    base = (assets.root / "trial.csv").read_text()
    raw, opts, desc, interesting = m.csv_mutation(rng, base)
    (d / "trial.csv").write_bytes(raw)
    shutil.copy2(assets.root / "trial.h5", d / "existing.h5")
    argv = ["import", "trial.csv", "-o", "existing.h5", "--force", *opts]
    argv.append("--json" if rng.random() < 0.3 else "-q")
    case = h.Case(cid, "csv/import", f"trial.csv: {desc}", argv, outputs=["existing.h5"])
    followups = []
    if interesting or rng.random() < 0.3:
        names = ["segment", "identify", "evaluate", "info", "export"]
        if not interesting:
            names = rng.sample(names, 2)
        for n in names:
            fargv, outs = FOLLOWUPS[n]
            followups.append(h.Case(f"{cid}/{n}", f"csv/{n}", f"imported trial.csv: {desc}",
                                    list(fargv), outputs=outs))
    return Planned(case, followups)


def _forms(bad: str) -> list[tuple[str, list[str], list[str]]]:
    return [
        ("info", ["info", bad], []),
        ("info-json", ["info", bad, "--json"], []),
        ("check", ["check", bad], []),
        ("evaluate-candidate", ["evaluate", bad, "--reference", "trial.h5", "--json"], []),
        ("evaluate-reference", ["evaluate", "trial.h5", "--reference", bad, "--json"], []),
        ("segment", ["segment", bad, "--json"], []),
        ("identify", ["identify", bad, "-o", "v.yaml", "-q", *IDENTIFY_FAST], ["v.yaml"]),
        ("identify-segments", ["identify", "trial.h5", "--segments", bad, "-o", "v2.yaml", "-q",
                               *IDENTIFY_FAST], ["v2.yaml"]),
        ("export-tum", ["export", bad, "-f", "tum", "-o", "x.tum", "-q"], ["x.tum"]),
        ("export-csv", ["export", bad, "-f", "csv", "-o", "xcsv", "-q"], ["xcsv"]),
        ("export-psins", ["export", bad, "-f", "psins", "-o", "x.psins", "-q"], ["x.psins"]),
        ("plot", ["plot", bad, "-o", "x.png", "-q", "--dpi", "40"], ["x.png"]),
    ]


def _h5_case(rng, cid, assets, d: Path) -> h.Case:
    _copy(assets, ["trial.h5"], d)
    special = rng.random() < 0.06
    if special:
        how = rng.choice(["fifo", "dev_zero", "directory", "loop", "missing", "dev_null"])
        bad = {"dev_zero": "/dev/zero", "dev_null": "/dev/null"}.get(how, "bad.h5")
        if how == "fifo":
            import os

            os.mkfifo(d / "bad.h5")
        elif how == "directory":
            (d / "bad.h5").mkdir()
        elif how == "loop":
            (d / "bad.h5").symlink_to("bad.h5")
        desc = f"input is {how}"
    else:
        src = rng.choice(["run.h5", "trial.h5", "seg.h5", "eval.h5"])
        bad = "bad.h5"
        desc = f"{src}: " + m.h5_mutation(rng, assets.root / src, d / bad)
    form, argv, outs = rng.choice(_forms(bad))
    return h.Case(cid, f"h5/{form}", desc, argv, outputs=outs)


@dataclass
class Result:
    verdicts: list[h.Verdict]

    def counts(self, prefix: str = "") -> dict[str, int]:
        return h.tally(v for v in self.verdicts if v.case.kind.startswith(prefix))

    def failing(self, classes=h.ACCEPTANCE) -> list[h.Verdict]:
        return [v for v in self.verdicts if set(v.failures) & set(classes)]


def iter_cases(seed: int, indices, assets: Assets, work: Path, keep: bool = False) -> Iterator[h.Verdict]:
    """Run the given case indices; yields a verdict per run (follow-ups included)."""
    for i in indices:
        d = work / f"case-{seed}-{i}"
        if d.exists():
            shutil.rmtree(d)
        d.mkdir(parents=True)
        try:
            planned = plan_case(seed, i, assets, d)
        except Exception as exc:  # a fuzzer bug: count it, and go on with the campaign
            case = h.Case(f"{seed}:{i}", "harness", "could not build the case", [])
            yield h.Verdict(case, h.Outcome([], None, None, False, 0.0, "", ""), ["harness_error"],
                            [f"{type(exc).__name__}: {exc}"[:300]])
            _rmtree(d)
            continue
        v = h.execute(planned.case, d, scratch=work)
        yield v
        if v.outcome.rc == 0 and not v.failures:
            for f in planned.followups:
                yield h.execute(f, d, scratch=work)
        if not keep:
            _rmtree(d)


def _rmtree(d: Path) -> None:
    import os
    import stat

    def onerror(func, path, exc):  # a FIFO or odd link is removed like a file
        try:
            os.chmod(path, stat.S_IRWXU)
        except OSError:
            pass
        try:
            os.unlink(path)
        except OSError:
            pass

    shutil.rmtree(d, onerror=onerror)


def run_campaign(seed: int, cases: int, assets: Assets, work: Path, start: int = 0) -> Result:
    return Result(list(iter_cases(seed, range(start, start + cases), assets, work)))


def format_counts(title: str, counts: dict[str, int]) -> str:
    keys = ["cases", "exit_0", "clean_exit_2_3", *h.CLASSES]
    return f"{title:<22}" + " ".join(f"{k}={counts[k]}" for k in keys)
