"""Randomized bodies: the ``randomize`` keyword's ranges, the per-episode draws, and the
bounded cache of what each draw implies (its model, packed rows and resting state).

``randomize={"c1": [3e4, 1.2e5], "beta_f_at_d0": {"low": 1.6e8, "high": 1.6e10}}`` draws
each named body or contact keyword at every reset from the env's ``np_random``.  A list
``[low, high]`` uses the key's default scale (:data:`RANDOMIZABLE`); a mapping
``{"low": .., "high": .., "log": bool}`` states it.  Exponents (``nu_*``) are drawn
uniformly among the integers of the range.  The checks that every drawn value is a valid
keyword live with the keywords (:meth:`EnvConfig.drawn_model`); here only the shape of
the ranges is checked.
"""

from __future__ import annotations

import itertools
import math
from collections import OrderedDict
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from contractile_gym import checks
from contractile_gym.physics.model import layout
from contractile_gym.physics.model.observation import observe_serial
from contractile_gym.physics.model.params import BodyModel
from contractile_gym.physics.rest import settle

UNIFORM, LOG, INTEGER = "uniform", "log-uniform", "integer"
# the keywords that can be drawn (the body and contact keywords but shape), each with its
# default scale: log-uniform for moduli, viscosities, contact length and coefficients
# (positive, and natural ranges span decades), uniform for size and density
RANDOMIZABLE = {
    "size": UNIFORM, "density": UNIFORM, "c1": LOG, "mu": LOG, "mu_v": LOG,
    "d0": LOG, "nu_r": INTEGER, "alpha_r": LOG, "nu_f": INTEGER, "beta_f_at_d0": LOG,
    "nu_d": INTEGER, "beta_d_at_d0": LOG, "nu_a": INTEGER, "beta_r_over_alpha_r": LOG,
    "beta_a_over_alpha_r": LOG,
}
# keys whose checks read no other key (Material's mu and mu_v bounds, the contact damping
# bounds at d0, the exponents' ranges): left out of the corners check_ranges builds
SINGLE_CHECKED = ("mu", "mu_v", "nu_f", "beta_f_at_d0", "nu_d", "beta_d_at_d0")
CACHE_SIZE = 4096  # drawn bodies kept (a few kB each): enough for N lanes x seeded reruns


@dataclass(frozen=True)
class Range:
    """One randomized keyword: its bounds (inclusive) and how it is drawn."""

    name: str
    low: float
    high: float
    scale: str  # UNIFORM, LOG or INTEGER

    def draw(self, rng: np.random.Generator) -> float | int:
        """One value in [low, high], from ``rng``."""
        if self.scale == INTEGER:
            return int(rng.integers(int(self.low), int(self.high) + 1))
        if self.scale == LOG:
            v = math.exp(rng.uniform(math.log(self.low), math.log(self.high)))
        else:
            v = rng.uniform(self.low, self.high)
        return min(max(v, self.low), self.high)  # exp(log(x)) may miss x by an ulp

    def ends(self) -> tuple[float | int, ...]:
        lo, hi = (int(self.low), int(self.high)) if self.scale == INTEGER else (self.low,
                                                                                self.high)
        return (lo,) if lo == hi else (lo, hi)


def parse_ranges(spec: Mapping | None) -> tuple[Range, ...]:
    """The ranges of ``spec`` in :data:`RANDOMIZABLE`'s order (so the draws' order does not
    depend on the mapping's); None or {} is no randomization."""
    if spec is None:
        return ()
    if not isinstance(spec, Mapping):
        raise checks.ParameterError(f"randomize must be a mapping of keyword -> [low, high], "
                                    f"got {checks.show(spec)}")
    allowed = ", ".join(RANDOMIZABLE)
    for name in spec:
        if name not in RANDOMIZABLE:
            raise checks.ParameterError(f"randomize: {checks.show(name)} cannot be randomized; "
                                        f"the keys that can: {allowed}")
    return tuple(_range(name, spec[name]) for name in RANDOMIZABLE if name in spec)


def _range(name: str, raw: object) -> Range:
    path = f"randomize.{name}"
    scale = RANDOMIZABLE[name]
    if isinstance(raw, Mapping):
        extra = set(raw) - {"low", "high", "log"}
        if extra or not {"low", "high"} <= set(raw):
            raise checks.ParameterError(f"{path} must be [low, high] or {{low, high, log}}, "
                                        f"got {checks.show(raw)}")
        low, high = raw["low"], raw["high"]
        if "log" in raw:
            log = checks.boolean(raw["log"], f"{path}.log")
            if scale == INTEGER and log:
                raise checks.ParameterError(f"{path}: an exponent is drawn among integers; "
                                            f"log must be false")
            if scale != INTEGER:
                scale = LOG if log else UNIFORM
    elif isinstance(raw, (list, tuple)) and len(raw) == 2:
        low, high = raw
    else:
        raise checks.ParameterError(f"{path} must be a list [low, high] (or a mapping "
                                    f"{{low, high, log}}), got {checks.show(raw)}")
    if scale == INTEGER:
        lo, hi = (float(checks.integer(v, f"{path}.{end}"))
                  for v, end in ((low, "low"), (high, "high")))
    else:
        lo, hi = (checks.number(v, f"{path}.{end}") for v, end in ((low, "low"), (high, "high")))
    if not lo <= hi:
        raise checks.ParameterError(f"{path}: low must be <= high, got [{lo:g}, {hi:g}]")
    if scale == LOG and not lo > 0:
        raise checks.ParameterError(f"{path} is drawn log-uniformly, so low must be > 0, got "
                                    f"{lo:g} (give {{low, high, log: false}} for a uniform "
                                    f"draw)")
    return Range(name, lo, hi, scale)


def check_ranges(ranges: tuple[Range, ...],
                 build: Callable[..., BodyModel]) -> None:
    """Every end of every range through ``build`` (the keywords' checks) with the other keys
    at their keyword values, then every corner of the box of the keys whose checks tie
    them to others (2**k builds, k <= 9): those checks (d0 against size, the cost of c1
    against density and size, alpha_r against its calibration, the adhesion traction
    against the repulsion) are monotone in each key, so a box whose corners pass has no
    draw that fails them."""
    for r in ranges:
        for end, v in zip(("low", "high"), r.ends(), strict=False):  # one end if equal
            try:
                build({r.name: v})
            except ValueError as err:
                raise checks.ParameterError(f"randomize.{r.name}: its {end} end {v:g} is not a "
                                            f"valid {r.name}: {err}") from None
    wide = [r for r in ranges if len(r.ends()) == 2 and r.name not in SINGLE_CHECKED]
    if len(wide) < 2:
        return
    for corner in itertools.product(*(r.ends() for r in wide)):
        values = dict(zip((r.name for r in wide), corner, strict=True))
        try:
            build(values, warn=False)
        except ValueError as err:
            raise checks.ParameterError(f"randomize: the draw {_show(values)} (a corner of the "
                                        f"ranges) is not a valid body: {err}") from None


def _show(values: Mapping[str, float | int]) -> str:
    return "{" + ", ".join(f"{k}: {v:g}" for k, v in values.items()) + "}"


@dataclass(frozen=True)
class DrawnBody:
    """What the env needs of one draw: the values (the ranges' order), the model, its
    packed rows, its resting state and the quantities derived from them."""

    values: tuple[float | int, ...]
    model: BodyModel
    packed: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    rest: np.ndarray  # settled on a level support (the env's incline aside)
    rest_clearance: float  # m, nearest distance to the support at rest
    weight: float  # m |g| (N per m), the control cost's divisor
    adhesion_max: float  # beta_a at adhesion level 1 (Pa m^nu_a)


class Randomizer:
    """Draws bodies for an env (``build`` turns values into a checked model) and keeps the
    last CACHE_SIZE draws, so that a seeded rerun does not settle its bodies again."""

    def __init__(self, ranges: tuple[Range, ...], build: Callable[..., BodyModel],
                 level: Callable[[BodyModel], BodyModel], gravity: float) -> None:
        self.ranges = ranges
        self.names = tuple(r.name for r in ranges)
        self._build = build
        self._level = level  # the model on a level support, whose rest state starts episodes
        self._gravity = gravity
        self._cache: OrderedDict[tuple, DrawnBody] = OrderedDict()
        self.hits = self.misses = 0

    def draw(self, rng: np.random.Generator) -> DrawnBody:
        values = tuple(r.draw(rng) for r in self.ranges)
        hit = self._cache.get(values)
        if hit is not None:
            self._cache.move_to_end(values)
            self.hits += 1
            return hit
        self.misses += 1
        body = self.body(values)
        self._cache[values] = body
        if len(self._cache) > CACHE_SIZE:
            self._cache.popitem(last=False)
        return body

    def body(self, values: tuple[float | int, ...]) -> DrawnBody:
        """The body of ``values`` (uncached): model, rows, rest state (settled: the cost)."""
        named = dict(zip(self.names, values, strict=True))
        try:
            model = self._build(named, warn=False)
            rest = settle(self._level(model))
        except ValueError as err:
            raise checks.ParameterError(f"randomize: the draw {_show(named)} is not a valid "
                                        f"body: {err}") from None
        packed = model.pack()
        prm, iprm, verts, drive = (p[None] for p in packed)
        row = observe_serial(np.zeros(1), rest[None], prm, iprm, verts, drive)[0]
        rest.setflags(write=False)  # shared by every lane that draws it
        return DrawnBody(values, model, packed, rest, float(row[layout.O_MIN_DISTANCE]),
                         model.mass * self._gravity, float(model.contact.beta_a))
