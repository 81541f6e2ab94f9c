"""One vocabulary for a body: an env takes a run config's body and contact sections."""

from __future__ import annotations

import gymnasium as gym
import pytest

import contractile_gym  # noqa: F401
from contractile_gym.paper import D0, FIG9_FRICTION_AT_D0
from contractile_gym.run_config import load_config

FIG9 = "configs/scenarios/fig9_crawl.yaml"


def test_an_env_takes_a_scenario_body():
    env = gym.make("ContractileCrawl-v0", body=FIG9).unwrapped
    scenario = load_config(FIG9).model
    assert env.model.material == scenario.material  # rho 400, c1 6e4, mu 100, mu_v 1e3
    assert env.model.contact == scenario.contact
    assert env.model.contact.beta_f == pytest.approx(FIG9_FRICTION_AT_D0 * D0**6)
    assert env.config.mu_v == 1e3 and env.config.beta_f_at_d0 == pytest.approx(1.6e10)
    env.reset(seed=0)
    env.step(env.action_space.sample())


def test_keywords_override_the_body_and_a_mapping_works_too():
    env = gym.make("ContractileCrawl-v0", body=FIG9, c1=9e4).unwrapped
    assert env.model.material.c1 == 9e4 and env.model.material.density == 400.0
    env = gym.make("ContractileJump-v0",
                   body={"body": {"shape": "square", "size": 0.8, "density": 500.0}}).unwrapped
    assert env.model.shape.kind == "polygon" and env.model.mass == pytest.approx(0.64 * 500)


@pytest.mark.parametrize(("body", "match"), [
    ({"body": {"shape": "disk", "c1": -1.0}}, "body.c1"),
    ({"body": {"shape": "disk"}, "contact": {"nu_f": 30}}, "contact.nu_f"),
    ({"body": {"shape": "disk", "colour": "red"}}, "body.colour"),
    ({"contact": {"d0": 0.002}}, "body"),
    ("configs/scenarios/no_such_file.yaml", "no_such_file.yaml"),
])
def test_a_bad_body_names_its_key(body, match):
    with pytest.raises(ValueError, match=match):
        gym.make("ContractileCrawl-v0", body=body)
