"""uuvgen: high-fidelity UUV motion data from the LAAV motion model (Lin et al., JMSE 2026, 14, 219).

Conventions, stated once for the whole package
----------------------------------------------
Frames
    ``n``  navigation frame, North-East-Down (NED), geodetic (WGS84).
    ``b``  body frame: x forward (bow), y starboard, z down (FRD).
    ``e``, ``i``  Earth-fixed and inertial frames.
    A name carries its frame: ``vel_n`` is a velocity in n; ``mat_nb`` rotates b into n
    (``vec_n = mat_nb @ vec_b``); ``rate_ib_b`` is the rate of b w.r.t. i, resolved in b.
Euler angles
    roll phi, pitch theta, heading psi, ZYX sequence: ``mat_nb = Rz(psi) Ry(theta) Rx(phi)``.
    Pitch positive nose up, roll positive starboard down, heading clockwise from north,
    stored in [0, 2 pi).
Signs of the commands (modelling conventions)
    positive rudder -> positive yaw rate (turn to starboard);
    positive stern plane -> positive pitch (nose up, climb).
Units
    Everything inside the library is SI with angles in radians. Degrees exist only at the
    human edge: YAML, terminal tables, CSV exports and plots.
Time
    seconds from the start of the mission (``t0 = 0``). IMU sample ``k`` integrates the
    interval ``(t[k-1], t[k]]`` (PSINS convention).
"""

__version__ = "0.1.0"


def open(path):  # noqa: A001 - ``uuvgen.open("run.h5")``, as ``h5py.File`` / ``xr.open_dataset``
    """Open any uuvgen artefact for analysis: ``uuvgen.open("run.h5").to_pandas()`` (a
    time-indexed DataFrame, units in the column names) or ``.to_xarray()`` (an
    ``xarray.Dataset`` with the HDF5's units); :mod:`uuvgen.io.open`."""
    from uuvgen.io.open import open as _open

    return _open(path)
