"""The value checks every layer uses (contractile_gym.checks): what each accepts, and
messages that name the key path and what it takes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from contractile_gym import checks
from contractile_gym.checks import ParameterError


@pytest.mark.parametrize("bounds, text", [
    ({}, ""),
    ({"gt": 0}, "> 0"),
    ({"ge": 0.5}, ">= 0.5"),
    ({"le": -1}, "<= -1"),
    ({"ge": 1e-12, "le": 0.1}, "in [1e-12, 0.1]"),
    ({"gt": 0, "lt": 1}, "in (0, 1)"),
    ({"ge": 1, "le": 2**63 - 1}, "in [1, 9223372036854775807]"),  # integers in full
])
def test_bounds_text(bounds, text):
    assert checks.bounds_text(**bounds) == text


@pytest.mark.parametrize("call, message", [
    (lambda: checks.number("1e3", "run.tol", ge=1e-12, le=0.1),
     "run.tol must be a number in [1e-12, 0.1], got '1e3'"),
    (lambda: checks.number(True, "body.c1"), "body.c1 must be a number, got True"),
    (lambda: checks.number(math.nan, "body.mu", ge=0), "body.mu must be finite, got nan"),
    (lambda: checks.number(0.0, "contact.d0", gt=0), "contact.d0 must be > 0, got 0"),
    (lambda: checks.number(10**400, "body.density"),
     "body.density is too large: an integer of about 401 digits"),
    (lambda: checks.integer(0, "n_envs", ge=1), "n_envs must be an integer >= 1, got 0"),
    (lambda: checks.integer(2.0, "contact.nu_r", ge=2, le=24),
     "contact.nu_r must be an integer in [2, 24], got 2.0"),
    (lambda: checks.integer(False, "seed"), "seed must be an integer, got False"),
    (lambda: checks.text("", "env_id"), "env_id must be a non-empty string, got ''"),
    (lambda: checks.mapping([1], "contact"), "contact must be a mapping, got [1]"),
    (lambda: checks.mapping({"nu_x": 3}, "contact", ("d0", "nu_r")),
     "unknown key 'contact.nu_x' (allowed: d0, nu_r)"),
    (lambda: checks.mapping({"colour": 1}, "", ("body",)), "unknown key 'colour' (allowed: body)"),
    (lambda: checks.fits_float({"a": [1.0, {"b": 10**400}]}, "top"),
     "top.a[1].b is too large"),
])
def test_messages_name_the_key_and_what_it_takes(call, message):
    with pytest.raises(ParameterError) as err:
        call()
    assert message in str(err.value)


def test_values_come_back_in_their_canonical_type():
    assert checks.number(np.float32(0.5), "x") == 0.5 and type(checks.number(3, "x")) is float
    assert checks.integer(np.int64(7), "n", ge=1) == 7
    assert type(checks.integer(np.int64(7), "n")) is int
    assert checks.mapping(None, "plots") == {}
    source = {"d0": 0.002}
    out = checks.mapping(source, "contact", ("d0",))
    assert out == source and out is not source  # a copy: parsers may pop from it
    checks.fits_float({"a": [10**300, 1.5, "text", True]}, "")  # all within a float's range
