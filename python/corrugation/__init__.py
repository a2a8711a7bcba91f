"""Wear-type rail corrugation growth under variable pass speeds.

The Python face of the Rust library ``corrugation`` (the modal feedback
model of "Investigation into the Effect of Speed Variation on the Growth of
Wear-Type Rail Corrugation"). Every function calls the library function the
command of the same name calls, with the same rules on its inputs, so that
the same inputs give the same numbers as the command line, bit for bit.
Keyword arguments are the command-line flags (``--damping-scale`` is
``damping_scale``). Units are SI (m, s, Hz, m/s).

>>> import corrugation as cg
>>> m = cg.Model.preset("table1")
>>> g = cg.growth(m, dist="normal", std=0.05)
>>> round(g["grind_interval_factor"], 2)
15.63

Errors: an input the command line refuses raises ``ValueError``, a missing
file ``FileNotFoundError``; Ctrl-C interrupts a long call
(``KeyboardInterrupt``). Computations release the GIL, so threads and Dask
workers run them in parallel. Many sites at once: ``corrugation.distributed``.

A real track: ``PhysicalModel.load(path)`` reads a physical file with a
``[track]`` table; ``response``, ``growth``, ``sweep`` and ``optimize``
take it wherever they take a ``Model`` (with the command line's
``contact_filter``, ``fmin``, ``fmax``), and ``fit_model`` fits it to a
``Model`` in the section form.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

from . import _corrugation
from ._corrugation import Model, PhysicalModel, Track, Train

__all__ = [
    "Model",
    "PhysicalModel",
    "fit_model",
    "response",
    "growth",
    "sweep",
    "simulate",
    "simulate_moving",
    "analytic",
    "optimize",
    "assess_site",
    "assess_site_report",
    "Track",
    "Train",
    "receptance",
    "track_summary",
]
__version__: str = _corrugation.__version__

PathLike = Union[str, "os.PathLike[str]"]


def _vector(name: str, values: Any) -> np.ndarray:
    """``values`` as a contiguous 1-D float64 array, without a copy where it
    already is one; integers and booleans are converted, complex numbers,
    strings and objects refused (``TypeError``), other shapes refused
    (``ValueError``)."""
    a = np.asarray(values)
    if a.dtype.kind not in "fiub":
        raise TypeError(
            f"{name}: expected real numbers, got an array of dtype {a.dtype}"
        )
    if a.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array, got shape {a.shape}")
    return np.ascontiguousarray(a, dtype=np.float64)


_FILTERS = (None, "none", "hertz")


def _track_keywords(model: Any, function: str, **given: Any) -> None:
    """Refuses the track-only keywords (``contact_filter``, ``fmin``,
    ``fmax``) on a modal model, and checks ``contact_filter``."""
    filt = given.get("contact_filter")
    if filt not in _FILTERS:
        raise ValueError(f"contact_filter = {filt!r}: must be None (the file's), "
                         "\"none\" or \"hertz\"")
    train = given.get("train")
    if train is not None and not isinstance(train, Train):
        raise TypeError(f"train = {train!r}: must be a corrugation.Train "
                        "(Train.load(path) or Train.from_toml(text))")
    if isinstance(model, PhysicalModel):
        return
    if train is not None:
        raise ValueError(
            f"train applies to a PhysicalModel with a [track] table, not to a Model in "
            f"{function}: a train needs the rail's transfer receptance between the wheels, "
            "and a modal model's modes act at one point")
    named = [k for k, v in given.items() if v is not None]
    if named:
        raise ValueError(
            f"{', '.join(named)} apply to a PhysicalModel (a physical file with a [track] "
            f"table), not to a Model in {function} (a modal model has no contact filter; "
            "its search is seeded by its modes)")


def _modal_keywords(**given: Any) -> None:
    """Refuses the modal-only keywords on a PhysicalModel."""
    named = [k for k, (v, default) in given.items() if v != default]
    if named:
        raise ValueError(
            f"{', '.join(named)} apply to modal models; a track has no modes, and its "
            "damping is its loss factors (edit them in the [track] table)")


def fit_model(
    physical: Union[PhysicalModel, PathLike],
    fmin: float = 20.0,
    fmax: float = 3000.0,
    max_order: int = 40,
    tolerance: float = 1e-3,
    points: int = 400,
    *,
    contact_filter: Optional[str] = None,
) -> Model:
    """The fitted model of a physical model with a track (a
    ``PhysicalModel``, or the path of its file): D(s) = k_c G / (1 + k_c G),
    G = G_w + G_r, fitted by vector fitting with D(0) = 1 over
    [``fmin``, ``fmax``] (Hz, the wheel's temporal frequency) from
    ``points`` log-spaced samples, at the lowest order up to ``max_order``
    whose error max |D_fit - D| / max |1 - D| meets ``tolerance``. The
    contact filter (the file's, or ``contact_filter``) is kept apart from
    the fit: A(s; a) = 1 + K_b H(k)^2 (1 - D(a s)).

    Returns a ``Model`` in the section form (``is_fitted``,
    ``fit_band_hz``, ``fit_error``, ``sections``); its ``to_toml()`` is the
    model of ``corrugation model --physical FILE --format toml``. A fit
    that misses the tolerance raises ``ValueError`` with the error reached
    and its order.
    """
    if not isinstance(physical, PhysicalModel):
        physical = PhysicalModel.load(os.fspath(physical))
    _track_keywords(physical, "fit_model", contact_filter=contact_filter)
    return _corrugation.fit_model(physical, float(fmin), float(fmax), int(max_order),
                                  float(tolerance), int(points), contact_filter)


def response(
    model: Union[Model, PhysicalModel],
    frequency_hz: Any,
    speed_ratio: float = 1.0,
    *,
    independent_modes: bool = False,
    contact_filter: Optional[str] = None,
    train: Optional[Train] = None,
) -> Any:
    """ln|A(i w; a)| of one pass at speed ratio ``a`` (eq 8), at the
    frequencies ``frequency_hz`` (Hz at mean speed, w = 2 pi f): exact in
    all modes, or the paper's independent-mode form (eq 11) with
    ``independent_modes``. Speed scaling: A(i w; a) = A(i a w; 1).

    On a ``PhysicalModel`` (a track): A = 1 + K_b H(k)^2 / (1 + k_c (G_w +
    G_r)(i a w)) on the receptances, with the file's contact filter or
    ``contact_filter`` ("none", "hertz"). On a fitted ``Model`` the
    frequencies times ``speed_ratio`` must lie in its ``fit_band_hz``.

    A scalar frequency gives a float, an array an array of the same length.
    The command line's ``response`` gives the same numbers on its grid.
    """
    _track_keywords(model, "response", contact_filter=contact_filter, train=train)
    scalar = np.ndim(frequency_hz) == 0
    f = _vector("frequency_hz", [frequency_hz] if scalar else frequency_hz)
    if isinstance(model, PhysicalModel):
        _modal_keywords(independent_modes=(independent_modes, False))
        out = _corrugation._track_response(model, f, speed_ratio, contact_filter, train)
    else:
        out = _corrugation.response(model, f, speed_ratio, independent_modes)
    return float(out[0]) if scalar else out


def growth(
    model: Union[Model, PhysicalModel],
    dist: str = "normal",
    *,
    std: Optional[float] = None,
    width95: Optional[float] = None,
    lower: Optional[float] = None,
    mode: Optional[float] = None,
    upper: Optional[float] = None,
    damping_scale: float = 1.0,
    independent_modes: bool = False,
    speeds_log: Optional[PathLike] = None,
    speed_unit: Optional[str] = None,
    speeds: Any = None,
    contact_filter: Optional[str] = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    train: Optional[Train] = None,
) -> Dict[str, Any]:
    """The expected growth rate under a speed distribution,
    G_r = max_w exp(E[ln|A(i w; x)|]) - 1 (eq 12-13, 33-34), beside the
    constant-speed baseline and the grind-interval factor
    f = ln(1 + G_r(constant)) / ln(1 + G_r) (fig 13).

    ``dist``: ``constant``, ``normal`` (eq 32), ``uniform`` (eq 30),
    ``triangular`` (eq 31), ``truncated-normal`` or ``empirical``; the spread
    by ``std`` or ``width95`` (symmetric about the mean speed), or bounds
    ``lower``/``mode``/``upper`` (mean ratio 1); ``empirical`` takes the
    observed speeds of ``speeds_log`` (a file, ``speed_unit`` kmh or ms) or
    ``speeds`` (m/s), whose mean replaces the model's mean speed.

    On a ``PhysicalModel`` (a track): G_r on the pass transfer on
    receptances, searched over [``fmin``, ``fmax``] (mean-speed Hz, default
    20 and 3000; with a measured receptance, its band divided by the speed
    ratios, as on the command line), with the file's contact filter or
    ``contact_filter``; the
    document of ``corrugation growth --physical FILE`` (with ``model``,
    what the analysis used, and ``peak_at_edge``). ``damping_scale`` and
    ``independent_modes`` apply to modal models only.

    Returns the document of ``corrugation growth --format json`` (same keys,
    same numbers).
    """
    _track_keywords(model, "growth", contact_filter=contact_filter, fmin=fmin, fmax=fmax,
                    train=train)
    s = None if speeds is None else _vector("speeds", speeds)
    log = None if speeds_log is None else os.fspath(speeds_log)
    if isinstance(model, PhysicalModel):
        _modal_keywords(damping_scale=(damping_scale, 1.0),
                        independent_modes=(independent_modes, False))
        return _corrugation._track_growth(
            model, dist, std, width95, lower, mode, upper, log, speed_unit, s,
            contact_filter, fmin, fmax, train,
        )
    return _corrugation.growth(
        model, dist, std, width95, lower, mode, upper, damping_scale,
        independent_modes, log, speed_unit, s,
    )


_SWEEP_SCALARS = ("dist", "spread_measure", "damping_scale", "independent_modes", "wheels",
                  "baseline_growth_rate", "baseline_peak_frequency_hz",
                  "model", "linear_limit_reason")
_SWEEP_LISTS = ("grind_interval_factor_reason", "peak_at_edge")


def sweep(
    model: Union[Model, PhysicalModel],
    dist: str = "uniform",
    *,
    std_max: Optional[float] = None,
    variance_max: Optional[float] = None,
    width95_max: Optional[float] = None,
    points: int = 41,
    damping_scale: float = 1.0,
    independent_modes: bool = False,
    contact_filter: Optional[str] = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    train: Optional[Train] = None,
) -> Dict[str, Any]:
    """G_r (eq 34) and the grind-interval factor against the spread of
    speeds, at ``points`` evenly spaced spreads from 0 to one of
    ``std_max``, ``variance_max`` (matched variance, fig 9) or
    ``width95_max`` (matched 95 % width, fig 11).

    On a ``PhysicalModel`` (a track): as ``growth`` on it (``contact_filter``,
    ``fmin``, ``fmax``), the document of ``corrugation sweep --physical
    FILE``.

    Returns the keys of ``corrugation sweep --format json``: the per-point
    columns as float64 arrays (``grind_interval_factor`` and the linear
    limit's columns NaN where the command line writes null),
    ``grind_interval_factor_reason`` and ``peak_at_edge`` lists, ``model``
    a dict.
    """
    _track_keywords(model, "sweep", contact_filter=contact_filter, fmin=fmin, fmax=fmax,
                    train=train)
    if isinstance(model, PhysicalModel):
        _modal_keywords(damping_scale=(damping_scale, 1.0),
                        independent_modes=(independent_modes, False))
        d = _corrugation._track_sweep(model, dist, std_max, variance_max, width95_max,
                                      points, contact_filter, fmin, fmax, train)
    else:
        d = _corrugation.sweep(model, dist, std_max, variance_max, width95_max,
                               points, damping_scale, independent_modes)
    for key, value in d.items():
        if key in _SWEEP_SCALARS or key in _SWEEP_LISTS:
            continue
        d[key] = np.array([np.nan if v is None else v for v in value], dtype=np.float64)
    return d


def simulate(
    model: Model,
    z0: Any,
    dx: float,
    speed_ratios: Any,
    acceleration: float = 1.0,
    *,
    threads: Optional[int] = None,
) -> np.ndarray:
    """The rail profile (m) after one pass at each speed ratio of
    ``speed_ratios``, over the initial profile ``z0`` (z(x_j) at
    x_j = j ``dx``, m): the time-domain multi-pass simulation, eq (1) and
    eq (4) per pass, exact first-order hold. With ``acceleration`` F > 1
    the wear gain is multiplied by F and each pass stands for F real passes
    (the paper's accelerated wear, eq 36).

    The same numbers as ``corrugation simulate --profile-csv P.csv
    --speeds-file S.txt --acceleration F``. Ctrl-C stops the run.
    """
    z = _vector("z0", z0)
    s = _vector("speed_ratios", speed_ratios)
    return _corrugation.simulate(model, z, float(dx), s, float(acceleration), threads)


def simulate_moving(
    model: PhysicalModel,
    z0: Any,
    dx: float,
    speed_ratios: Any,
    *,
    train: Optional[Train] = None,
    contact: str = "linear",
    contact_filter: Optional[str] = None,
    wavelengths: Optional[Tuple[float, float]] = None,
) -> np.ndarray:
    """The rail profile (m) after one pass of the wheels at each speed ratio
    of ``speed_ratios`` over ``z0`` (z(x_j) at x_j = j ``dx``, m; x = 0 above
    a sleeper), the wheels rolling over the track's supports in the time
    domain (docs/model.md, "The moving wheel": the ring of the track's
    Timoshenko elements, each wheel's contact linear or ``contact="hertz"``
    with contact loss, each laying its wear where it is). ``model`` is a
    PhysicalModel with a modelled ``[track]`` (not a measured receptance);
    ``train`` its wheels (one wheel at the file's load and mass without
    one); ``wavelengths`` = (shortest, longest) m the profile holds, which
    sizes the ring (default (2 dx, len(z0) dx)).

    The same numbers as ``corrugation simulate --physical FILE --moving
    --profile-csv P.csv --speeds-file S.txt [--train T.toml]``. A ring that
    would need more than the memory available raises ``MemoryError``;
    Ctrl-C stops the run.
    """
    if not isinstance(model, PhysicalModel):
        raise TypeError(f"model = {model!r}: simulate_moving needs a PhysicalModel with a "
                        "[track] table (PhysicalModel.load(path))")
    _track_keywords(model, "simulate_moving", contact_filter=contact_filter, train=train)
    z = _vector("z0", z0)
    s = _vector("speed_ratios", speed_ratios)
    band = None if wavelengths is None else (float(wavelengths[0]), float(wavelengths[1]))
    return _corrugation._simulate_moving(model, z, float(dx), s, train, contact,
                                         contact_filter, band)


def analytic(
    model: Model,
    profile: str,
    speed_ratios: Any,
    x: Any,
    *,
    amplitude: Optional[float] = None,
    wavelength: Optional[float] = None,
    bump_length: Optional[float] = None,
    position: Optional[float] = None,
    tolerance: float = 1e-8,
    precision: str = "auto",
    full_output: bool = False,
) -> Any:
    """The analytic profile (m) after one pass at each speed ratio, at the
    positions ``x`` (m): the residues of W(s) Z_0(s) (eq 14-29), with a
    stated error bound. ``profile``: ``impulse``, ``step``, ``sine``
    (``wavelength``) or ``bump`` (``bump_length``, ``position``);
    ``amplitude`` its size (defaults as the command line's).

    Returns z as an array; with ``full_output`` the keys of
    ``corrugation analytic --format json`` (``x``, ``z``, ``point_error``,
    ``error_estimate``, ``precision``, ``passes``, ...). A result the
    numerics cannot deliver to ``tolerance`` raises ``ValueError``.
    """
    d = _corrugation.analytic(
        model, profile, _vector("speed_ratios", speed_ratios), _vector("x", x),
        amplitude, wavelength, bump_length, position, tolerance, precision,
    )
    return d if full_output else d["z"]


def optimize(
    model: Union[Model, PhysicalModel],
    min_ratio: float,
    max_ratio: float,
    *,
    max_std: Optional[float] = None,
    timetable: bool = False,
    speed_precision: float = 0.0,
    robust_damping: Optional[Tuple[float, float]] = None,
    robust_frequency: Optional[Tuple[float, float]] = None,
    atoms: Optional[int] = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    tolerance: float = 1e-4,
    contact_filter: Optional[str] = None,
    train: Optional[Train] = None,
) -> Dict[str, Any]:
    """The speed policy within [``min_ratio``, ``max_ratio``] with the
    least peak growth: min over distributions p of max_w E_p[ln|A(i w; x)|]
    (a minimax linear program, verified on a fine grid), compared with the
    conventional distributions of the same limits.

    On a ``PhysicalModel`` (a track): the policy on the pass transfer on
    receptances over [``fmin``, ``fmax``] (mean-speed Hz, default 20 and
    3000; with a measured receptance, its band over the policy's speed
    ratios, as the command line), with the file's contact filter or
    ``contact_filter``; the document of ``corrugation optimize --physical
    FILE``.

    Returns the document of ``corrugation optimize --format json``.
    """
    _track_keywords(model, "optimize", contact_filter=contact_filter, train=train)
    if isinstance(model, PhysicalModel):
        return _corrugation._track_optimize(
            model, min_ratio, max_ratio, max_std, timetable, speed_precision,
            robust_damping, robust_frequency, atoms, fmin, fmax, tolerance, contact_filter,
            train,
        )
    return _corrugation.optimize(
        model, min_ratio, max_ratio, max_std, timetable, speed_precision,
        robust_damping, robust_frequency, atoms, fmin, fmax, tolerance,
    )


def assess_site(path: PathLike) -> Dict[str, Any]:
    """A site assessment from the site TOML at ``path`` (paths in it relative
    to its folder; docs/formats.md): growth under the observed speeds, at
    constant speed and under the optimal policy, the one-third-octave
    forecast of the measured roughness and the time to the limit.

    Returns the document of ``corrugation site --site PATH``.
    """
    return _corrugation.assess_site(os.fspath(path))


def assess_site_report(path: PathLike) -> Tuple[Dict[str, Any], str]:
    """The site assessment of :func:`assess_site` and its Markdown report.

    Returns ``(document, markdown)``: the ``site.json`` and ``report.md``
    of ``corrugation site --site PATH --out-dir DIR``.
    """
    return _corrugation.assess_site_report(os.fspath(path))


Position = Union[str, float, None]


def _position(position: Position) -> Any:
    """``position`` as the compiled module takes it: None, "sleeper",
    "midspan", or metres past a sleeper (a float; NumPy scalars too)."""
    if position is None or isinstance(position, str):
        return position
    if isinstance(position, (bool, np.bool_)):
        raise ValueError(f"position = {position!r}: must be \"sleeper\", \"midspan\" "
                         "or metres past a sleeper")
    if isinstance(position, (int, float, np.integer, np.floating)):
        return float(position)
    return position


def receptance(
    track: Track,
    frequency_hz: Any,
    position: Position = None,
    distance: float = 0.0,
) -> Any:
    """The rail's vertical receptance G (m/N, time dependence e^{i w t}) of
    ``track`` at the frequencies ``frequency_hz`` (Hz, each >= 0): the
    displacement ``distance`` m along the rail (either sign; 0: the
    driving point) from a unit harmonic force at ``position`` ("sleeper",
    "midspan", or metres past a sleeper; default: the track file's
    ``contact_position``). A Timoshenko rail on continuous or discrete
    supports (docs/model.md, "Track"), or a measured receptance
    interpolated in its band (which refuses a position and a distance).

    A scalar frequency gives a complex number, an array a complex128 array
    of the same length. The same numbers as ``corrugation receptance
    --format json`` (``real``, ``imag``) at the same frequencies.
    """
    pos = _position(position)
    if np.ndim(frequency_hz) == 0:
        f = _vector("frequency_hz", [frequency_hz])
        return complex(_corrugation.receptance(track, f, pos, float(distance))[0])
    f = _vector("frequency_hz", frequency_hz)
    return _corrugation.receptance(track, f, pos, float(distance))


def track_summary(
    track: Track,
    fmin: float,
    fmax: float,
    points: int = 400,
    log: bool = True,
    decay: bool = False,
    *,
    position: Position = None,
    distance: float = 0.0,
) -> Dict[str, Any]:
    """The track's characteristic frequencies found on its receptance at
    ``points`` frequencies from ``fmin`` to ``fmax`` (Hz; log-spaced with
    ``log``, else linear): the track resonance (the low-frequency peak of
    |G|) and, on discrete supports, the pinned-pinned resonance (the peak
    of |G_midspan| nearest the bay's Timoshenko pinned-pinned frequency
    ``pinned_pinned_formula_hz``, within a factor 1.15 of it, where
    |G_midspan| / |G_sleeper| >= 2), each refined by
    Brent's maximiser of ln|G| over ln f; with ``decay`` the decay rate
    of rail waves (dB/m) at each frequency (modelled tracks only).

    Returns the document of ``corrugation receptance --summary FILE``
    (keys ``support``, ``position_m``, ``distance_m``,
    ``track_resonance_hz``, ``track_resonance_magnitude`` (m/N), ...,
    ``method``, and ``decay`` with ``decay``).
    """
    return _corrugation.track_summary(
        track, float(fmin), float(fmax), int(points), bool(log), bool(decay),
        _position(position), float(distance),
    )
