"""A trial flown in a uniform steady current, made exactly from one flown in still water.

For a uniform, steady current c the vehicle's hydrodynamics see only its velocity through
the water, so its motion relative to the water is the same in any such current (Galilean
invariance of the relative-velocity equations, Fossen 2021 Sec. 10.3): the attitude, rates,
commands and through-water velocity are unchanged and, over ground,

    north/east += c t,   vel_n += c,   vel_b += C_n^b c   (u, v, w logged over ground, as
                                                           trial K logs them),

lat/lon from north/east by the data README's tangent-plane mapping. An aggressive trial in
a current (the kind held back for issue 11) from trial A, with a current of our choosing.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

LAT0_DEG, LON0_DEG = 30.633, 120.2       # the data README's tangent point (WGS84)
_A, _F = 6378137.0, 1 / 298.257223563


def _radii(lat_deg: float) -> tuple[float, float]:
    e2 = _F * (2 - _F)
    s = math.sin(math.radians(lat_deg))
    r_n = _A / math.sqrt(1 - e2 * s * s)
    return r_n * (1 - e2) / (1 - e2 * s * s), r_n


def trial_in_current(src: Path, dest: Path, speed_mps: float, towards_deg: float) -> tuple[float, float]:
    """Write ``src`` (a REMUS trial CSV of ../shared/data) flown in a current of
    ``speed_mps`` setting towards ``towards_deg`` to ``dest``; returns (north, east) m/s."""
    cn = speed_mps * math.cos(math.radians(towards_deg))
    ce = speed_mps * math.sin(math.radians(towards_deg))
    r_m, r_n = _radii(LAT0_DEG)
    with open(src, newline="") as fh:
        rows = list(csv.DictReader(fh))
    cols = list(rows[0])
    for r in rows:
        t = float(r["t_s"])
        n, e = float(r["north_m"]) + cn * t, float(r["east_m"]) + ce * t
        phi, th, psi = (math.radians(float(r[k])) for k in ("roll_deg", "pitch_deg", "heading_deg"))
        cph, sph, cth, sth, cps, sps = (math.cos(phi), math.sin(phi), math.cos(th), math.sin(th),
                                        math.cos(psi), math.sin(psi))
        c_bn = np.array([[cth * cps, sph * sth * cps - cph * sps, cph * sth * cps + sph * sps],
                         [cth * sps, sph * sth * sps + cph * cps, cph * sth * sps - sph * cps],
                         [-sth, sph * cth, cph * cth]])
        cb = c_bn.T @ np.array([cn, ce, 0.0])
        u, v, w = (float(r[k]) + cb[i] for i, k in enumerate(("u_mps", "v_mps", "w_mps")))
        vn, ve, vd = float(r["vn_mps"]) + cn, float(r["ve_mps"]) + ce, float(r["vd_mps"])
        r.update(north_m=f"{n:.3f}", east_m=f"{e:.3f}",
                 lat_deg=f"{LAT0_DEG + math.degrees(n / r_m):.8f}",
                 lon_deg=f"{LON0_DEG + math.degrees(e / (r_n * math.cos(math.radians(LAT0_DEG)))):.8f}",
                 u_mps=f"{u:.4f}", v_mps=f"{v:.4f}", w_mps=f"{w:.4f}", vn_mps=f"{vn:.4f}",
                 ve_mps=f"{ve:.4f}", speed_mps=f"{math.sqrt(vn * vn + ve * ve + vd * vd):.4f}",
                 current_n_mps=f"{cn:.3f}", current_e_mps=f"{ce:.3f}")
    with open(dest, "w", newline="") as fh:
        wr = csv.DictWriter(fh, cols)
        wr.writeheader()
        wr.writerows(rows)
    return cn, ce
