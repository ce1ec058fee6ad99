"""The PSINS script of a plan: the ``trjsegment`` calls and the ``trjsimu`` call that render
it in the PSINS toolbox itself, so that a PSINS user can check ``--model psins`` (or use the
plan in PSINS directly).

Library use::

    from uuvgen.generate import load_inputs
    from uuvgen.model.psins_script import write_psins_script
    write_psins_script(load_inputs("missions/table3.yaml", rate_hz=10), "table3.m",
                       transition_s=5.0)

The script runs unchanged in MATLAB or GNU Octave with PSINS on the path (its ``base``
folders and the ``psinsenvi.m`` that ``psinsinit`` writes). It sets PSINS's Earth to
uuvgen's (``glvf`` with the WGS84 ellipsoid and Earth rate), builds ``seg`` call by call
(one comment per plan segment), runs ``trj = trjsimu(avp0, seg.wat, ts, 1)`` at the plan's
sample interval and saves ``avp``, ``imu``, ``avp0``, ``wat``, ``ts`` and ``t0`` (the
plan's start time: row k of ``avp`` is at ``t0 + avp(k, 10)``) to the ``.mat`` file named on
its first code line, by default ``<script name>_psins.mat`` beside the script.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from uuvgen.errors import ParameterError
from uuvgen.model.psins import Call, PsinsMotion
from uuvgen.nav import earth

_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,62}$")
_UNPRINTABLE = re.compile(r"[^\x20-\x7e]")


def _num(x: float) -> str:
    """A double exactly as MATLAB reads it back (shortest round-trip form)."""
    x = float(x)
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def _vec(v) -> str:
    return "[" + "; ".join(_num(x) for x in v) + "]"


def _text(s: object, limit: int = 100) -> str:
    """A one-line comment-safe rendering of user text."""
    t = _UNPRINTABLE.sub("?", str(s))
    return t if len(t) <= limit else t[: limit - 3] + "..."


def _call(c: Call) -> str:
    args = ["seg", f"'{c.kind}'", _num(c.lasting)]
    if c.kind == "user":
        args += [_vec(c.w), _vec(c.a)]
    elif c.kind in ("accelerate", "deaccelerate"):
        args += ["[]", _num(c.a)]  # type: ignore[arg-type]
    elif c.w is not None:
        args.append(_num(c.w))  # type: ignore[arg-type]
        if c.var1 is not None:
            args += ["[]", _num(c.var1)]
    return f"seg = trjsegment({', '.join(args)});"


def check_script_path(path: str | Path) -> Path:
    """A script MATLAB and Octave can run by name: ``NAME.m`` with NAME a MATLAB identifier."""
    p = Path(path)
    if p.suffix != ".m" or not _NAME.match(p.stem):
        raise ParameterError("path", f"{_text(p.name)!r} is not a MATLAB script name; expected "
                                     "NAME.m, NAME a letter then letters, digits or '_' "
                                     "(at most 63)")
    return p


def _segment_comment(k: int, c, mission) -> str:
    seg = mission.segments[k]
    t0, d = float(c.t[k]), float(c.duration[k])
    parts = [f"speed {c.speed[k]:.6g} m/s"]
    if c.yaw_rate[k] != 0.0:
        parts.append(f"yaw rate {math.degrees(c.yaw_rate[k]):.6g} deg/s")
    if c.pitch[k] != 0.0:
        parts.append(f"pitch {math.degrees(c.pitch[k]):.6g} deg")
    note = f" ({_text(seg.note, 60)})" if getattr(seg, "note", None) else ""
    return f"% segment {k + 1}, {t0:g}-{t0 + d:g} s: {', '.join(parts)}{note}"


def psins_script(inputs, transition_s: float | None = None, mat_name: str = "plan_psins.mat",
                 source: str | None = None) -> str:
    """The PSINS script (text) that renders ``inputs``' mission as ``--model psins`` does,
    at the mission's rate; ``mat_name``: the output file it names (beside the script)."""
    from uuvgen import __version__
    from uuvgen.generate import build_motion, current_vector

    motion, table = build_motion(inputs, "psins", transition_s)
    assert isinstance(motion, PsinsMotion)
    mission = inputs.mission
    start = mission.start
    ts = 1.0 / mission.rate
    lines = [
        f"% {_text(mission.name, 80)}: the plan rendered by the PSINS toolbox (trjsegment + trjsimu).",
        f"% Written by uuvgen {__version__} from {_text(source or inputs.mission_path)}"
        f" at {mission.rate:g} Hz, transition {motion.transition_s:g} s;",
        "% `uuvgen generate ... --model psins` gives the same trajectory (docs/model/psins.md).",
        "% Run it with the PSINS toolbox on the MATLAB or Octave path. It saves trjsimu's avp and",
        "% imu (with avp0, wat, ts and t0: row k of avp is at t0 + avp(k,10)) to this file:",
        f"out = fullfile(fileparts(mfilename('fullpath')), '{mat_name}');",
    ]
    current = current_vector(mission)
    if current is not None:
        lines.append(f"% Note: the plan's current ({current[0]:g} m/s north, {current[1]:g} m/s east) is in "
                     "uuvgen's run only: trjsimu has none.")
    lines += [
        "",
        "glvs;                          % PSINS's global constants (glv) first",
        f"glv = glvf({_num(earth.A_M)}, 1/298.257223563, {_num(earth.OMEGA_IE)});"
        "  % uuvgen's Earth: WGS84 ellipsoid, Earth rate",
        f"ts = {_num(ts)};  % trjsimu's step, s ({mission.rate:g} Hz)",
        f"t0 = {_num(start.time)};  % the plan's start time, s",
        "% start: [pitch; roll; yaw] (rad; yaw counter-clockwise = -heading), speed along the body,",
        f"% [lat; lon; height] (rad, rad, m); heading {math.degrees(start.heading):.10g} deg, "
        f"depth {start.depth:g} m",
        f"att0 = {_vec([start.pitch, start.roll, -start.heading])};",
        f"v0 = {_num(start.speed)};",
        f"pos0 = {_vec([start.lat, start.lon, -start.depth])};",
        "avp0 = [att0; a2mat(att0)*[0; v0; 0]; pos0];",
        "",
        "seg = trjsegment([], 'init', v0);",
    ]
    last = -1
    for call in motion.calls:
        if call.segment != last:
            lines.append(_segment_comment(call.segment, table, mission))
            last = call.segment
        lines.append(_call(call))
    lines += [
        "",
        "timebar(0, 0);  % no progress window (PSINS >= 2022.11; a headless Octave has none)",
        "trj = trjsimu(avp0, seg.wat, ts, 1);",
        "avp = trj.avp;  imu = trj.imu;  wat = seg.wat;",
        "save(out, 'avp', 'imu', 'avp0', 'wat', 'ts', 't0', '-v7');",
        "fprintf('%s: %d PSINS samples over %g s\\n', out, size(avp, 1), size(avp, 1)*ts);",
        "",
    ]
    return "\n".join(lines)


def write_psins_script(inputs, path: str | Path, transition_s: float | None = None,
                       force: bool = False, mat_name: str | None = None) -> Path:
    """Write :func:`psins_script` to ``path`` (``NAME.m``; published whole, never clobbering
    without ``force``); the script saves to ``mat_name`` (default ``NAME_psins.mat``)."""
    from uuvgen.io.publish import check_target, published_file

    p = check_script_path(path)
    name = mat_name if mat_name is not None else f"{p.stem}_psins.mat"
    if "'" in name or _UNPRINTABLE.search(name):
        raise ParameterError("mat_name", f"{_text(name)!r}: expected a file name without quotes "
                                         "or control characters")
    text = psins_script(inputs, transition_s, name)
    check_target(p, force)
    with published_file(p, force=force) as tmp:
        tmp.write_text(text, encoding="ascii")
    return p


def avp_differences(avp, nav, t0: float = 0.0) -> dict:
    """Sample-by-sample differences between a PSINS ``avp`` (``trjsimu``'s: row k at time
    ``t0 + avp(k, 10)``) and a uuvgen navigation history ``nav`` on the same time grid:
    ``t`` (s), ``attitude`` (rad, the rotation angle between the two attitudes), ``velocity``
    (m/s, norm of the difference), ``horizontal`` and ``height`` (m), one value per PSINS row
    that ``nav`` has a sample for."""
    import numpy as np

    from uuvgen.io.export import frames
    from uuvgen.nav.earth import radii

    avp = np.atleast_2d(np.asarray(avp, float))
    if avp.shape[1] != 10:
        raise ParameterError("avp", f"expected PSINS's N x 10 avp (got shape {avp.shape})")
    t = t0 + avp[:, 9]
    dt = float(nav.t[1] - nav.t[0])
    k = np.rint((t - nav.t[0]) / dt).astype(np.int64)
    ok = (k >= 0) & (k < len(nav.t))
    ok[ok] &= np.abs(nav.t[k[ok]] - t[ok]) < 1e-6 * dt
    a, k = avp[ok], k[ok]
    c_psins = frames.psins_dcm(a[:, 0:3])
    c_ours = frames.T_NED_ENU @ frames.dcm_nb(nav.att[k]) @ frames.T_FRD_RFU
    rel = np.einsum("nji,njk->nik", c_psins, c_ours)
    cos = np.clip(0.5 * (np.trace(rel, axis1=1, axis2=2) - 1.0), -1.0, 1.0)
    skew = np.stack([rel[:, 2, 1] - rel[:, 1, 2], rel[:, 0, 2] - rel[:, 2, 0],
                     rel[:, 1, 0] - rel[:, 0, 1]], axis=1)
    angle = np.arctan2(0.5 * np.linalg.norm(skew, axis=1), cos)
    vel = frames.apply(frames.T_NED_ENU, nav.vel_n[k])
    rm, rn = radii(nav.lat[k])
    h = -np.asarray(nav.depth, float)[k]
    north = (nav.lat[k] - a[:, 6]) * (rm + h)
    east = ((nav.lon[k] - a[:, 7] + np.pi) % (2 * np.pi) - np.pi) * (rn + h) * np.cos(nav.lat[k])
    return {"t": t[ok], "attitude": angle, "velocity": np.linalg.norm(vel - a[:, 3:6], axis=1),
            "horizontal": np.hypot(north, east), "height": np.abs(h - a[:, 8])}
