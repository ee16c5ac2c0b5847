"""The wave sensors' settings: which sensor (:data:`SENSOR_KINDS`, :func:`sensor_kind`), a
marine radar's scans (:class:`RadarConfig`) and up-wave buoys (:class:`BuoyConfig`), each
field checked (:func:`sensor_config`). What they measure and what the preview predicted
from it is :mod:`gyro_env.sea.prediction`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields

import numpy as np

from gyro_env.params import InputTypeError, check_fields, check_int, check_number, check_numbers


#: what ``wave_sensor`` takes (besides ``False``: no sensor; ``True`` is ``"perfect"``)
SENSOR_KINDS = ("perfect", "radar", "buoy")


def sensor_kind(value) -> str | None:
    """``wave_sensor`` as a kind: ``None`` (``False``: no sensor), ``"perfect"`` (``True``
    or ``"perfect"``), ``"radar"`` or ``"buoy"``; anything else is an
    :class:`~gyro_env.params.InputTypeError` naming ``wave_sensor``."""
    if value is False or (isinstance(value, np.bool_) and not value):
        return None
    if value is True or (isinstance(value, np.bool_) and value):
        return "perfect"
    if isinstance(value, str) and value in SENSOR_KINDS:
        return value
    raise InputTypeError(f"wave_sensor must be True or False, or one of {list(SENSOR_KINDS)} "
                         f"(True is 'perfect': the exact preview); got {value!r}")


def _nonneg_finite(name, value):
    return check_number(name, value, strict=False, high=10.0, finite=True,
                        what=" (a fraction of the sea's standard deviation Hs/4)")


#: samples a sensor's record may hold (points x frames): its predictor's covariance over
#: them is at most 4000^2 doubles (128 MB) at a reset
MAX_SENSOR_SAMPLES = 4000
RADAR_CHECKS = {
    "r_min_m": lambda n, v: check_number(n, v, strict=False, high=1e5, finite=True,
                                         what=" m (range up-wave of the pile)"),
    "r_max_m": lambda n, v: check_number(n, v, high=1e5, finite=True,
                                         what=" m (range up-wave of the pile)"),
    "cell_m": lambda n, v: check_number(n, v, high=1e4, finite=True, what=" m"),
    "scan_period_s": lambda n, v: check_number(n, v, high=60.0, finite=True, what=" s"),
    "n_scans": lambda n, v: check_int(n, v, low=1, high=201),
    "noise_std": _nonneg_finite,
    "coherent_std": _nonneg_finite,
}


@dataclass(frozen=True)
class RadarConfig:
    """An X-band radar's wave image up-wave of the pile (defaults and sources: the module
    docstring). Range cells every ``cell_m`` from ``r_min_m`` to ``r_max_m`` (m, along the
    waves' mean direction), a scan every ``scan_period_s``, the last ``n_scans`` kept;
    the inversion's errors: ``noise_std`` (white) and ``coherent_std`` (moving with the
    waves), fractions of the sea's standard deviation ``Hs / 4``."""

    r_min_m: float = 100.0
    r_max_m: float = 700.0
    cell_m: float = 7.5
    scan_period_s: float = 1.5
    n_scans: int = 30
    noise_std: float = 0.3
    coherent_std: float = 0.5

    def __post_init__(self) -> None:
        check_fields(self, RADAR_CHECKS)
        if self.r_max_m <= self.r_min_m:
            raise ValueError(f"r_max_m must exceed r_min_m={self.r_min_m:g} m (the range "
                             f"r_min_m-r_max_m up-wave); got r_max_m={self.r_max_m!r}")
        if self.cell_m > self.r_max_m - self.r_min_m:
            raise ValueError(f"cell_m must be at most r_max_m - r_min_m = "
                             f"{self.r_max_m - self.r_min_m:g} m; got {self.cell_m!r}")
        n = self.n_points                       # counted before any array is built
        if n > 2000:
            many = f"{n}" if n < 10 ** 9 else "over a billion"
            raise ValueError(f"the radar image would hold {many} range cells (at most 2000; "
                             f"cell_m={self.cell_m:.3g} m): a larger cell_m or a shorter range")
        if n * self.n_frames > MAX_SENSOR_SAMPLES:
            raise ValueError(f"the radar's record holds {n} cells x {self.n_frames} scans = "
                             f"{n * self.n_frames} samples (at most {MAX_SENSOR_SAMPLES}): "
                             "fewer scans, a larger cell_m or a shorter range")

    kind = "radar"

    @property
    def n_points(self) -> int:
        """The number of range cells (a count too large for an integer, from a cell size
        next to zero, is capped at 2^62: the checks refuse it, naming the size)."""
        q = (self.r_max_m - self.r_min_m) / self.cell_m + 1e-9
        return int(math.floor(min(q, 2.0 ** 62))) + 1

    def points_m(self) -> np.ndarray:
        """The range cells' distances up-wave (m)."""
        return self.r_min_m + self.cell_m * np.arange(self.n_points)

    @property
    def period_s(self) -> float:
        return self.scan_period_s

    @property
    def n_frames(self) -> int:
        return self.n_scans

    @property
    def continuous(self) -> bool:             # an image: every range between the cells
        return True


def _distances(name, value):
    d = check_numbers(name, value, strict=False, high=1e5, finite=True,
                      what=" (m up-wave of the pile)")
    if not d:
        raise ValueError(f"{name} must hold at least one distance (m up-wave)")
    if len(set(d)) != len(d):
        raise ValueError(f"{name} must not repeat a distance; got {value!r}")
    return tuple(sorted(d))


BUOY_CHECKS = {
    "distances_m": _distances,
    "sample_period_s": lambda n, v: check_number(n, v, high=60.0, finite=True, what=" s"),
    "record_s": lambda n, v: check_number(n, v, high=3600.0, finite=True, what=" s"),
    "noise_std": _nonneg_finite,
}


@dataclass(frozen=True)
class BuoyConfig:
    """Wave buoys at ``distances_m`` up-wave of the pile (on the waves' mean direction),
    their heave sampled every ``sample_period_s``, the last ``record_s`` kept, white noise
    ``noise_std`` (a fraction of ``Hs / 4``). Defaults and sources: the module docstring."""

    distances_m: tuple = (100.0, 200.0, 300.0)
    sample_period_s: float = 0.5
    record_s: float = 80.0
    noise_std: float = 0.05

    def __post_init__(self) -> None:
        check_fields(self, BUOY_CHECKS)
        if self.record_s < self.sample_period_s:
            raise ValueError(f"record_s must be at least sample_period_s="
                             f"{self.sample_period_s:g} s; got {self.record_s!r}")
        if len(self.distances_m) * self.n_frames > MAX_SENSOR_SAMPLES:
            raise ValueError(f"the buoys' record holds more than {MAX_SENSOR_SAMPLES} samples: "
                             "fewer buoys, a shorter record_s or a longer sample_period_s")

    kind = "buoy"
    coherent_std = 0.0

    def points_m(self) -> np.ndarray:
        return np.asarray(self.distances_m, float)

    @property
    def period_s(self) -> float:
        return self.sample_period_s

    @property
    def n_frames(self) -> int:
        return int(math.floor(self.record_s / self.sample_period_s + 1e-9)) + 1

    @property
    def continuous(self) -> bool:
        return False


_CONFIGS = {"radar": RadarConfig, "buoy": BuoyConfig}


def sensor_config(kind: str | None, config=None):
    """The sensor configuration of ``kind`` (:func:`sensor_kind`): ``None`` for no sensor
    and the exact one (which take no configuration), else ``config`` -- a
    :class:`RadarConfig` / :class:`BuoyConfig`, a mapping of its fields (JSON-friendly), or
    ``None`` for the defaults -- checked; ``wave_sensor_config`` names the argument."""
    if kind not in _CONFIGS:
        if config is not None:
            raise ValueError(f"wave_sensor_config is for wave_sensor='radar' or 'buoy'; got "
                             f"{config!r} with wave_sensor={'perfect' if kind else False!r}")
        return None
    cls = _CONFIGS[kind]
    if config is None:
        return cls()
    if isinstance(config, Mapping):
        unknown = set(config) - {f.name for f in fields(cls)}
        if unknown:
            raise ValueError(f"wave_sensor_config: unknown {cls.__name__} fields "
                             f"{sorted(map(str, unknown))}; known: "
                             f"{[f.name for f in fields(cls)]}")
        cfg = dict(config)
        if "distances_m" in cfg and isinstance(cfg["distances_m"], list):
            cfg["distances_m"] = tuple(cfg["distances_m"])
        return cls(**cfg)
    if not isinstance(config, cls):
        raise TypeError(f"wave_sensor_config must be a {cls.__name__} (or a dict of its "
                        f"fields) for wave_sensor={kind!r}; got {config!r}")
    return config
