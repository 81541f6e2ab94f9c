"""contractile_gym: a soft contractile body crawling and jumping on a hard support.

Layers (each imports only those before it):
``contractile_gym.physics`` (numba core, no gym) -> ``simulate`` / ``cli``;
``contractile_gym.envs`` (Gymnasium environments) -> ``rendering`` (pygame, on demand).

Importing the package registers ``ContractileCrawl-v0`` and ``ContractileJump-v0`` with
Gymnasium by string entry points only (nothing heavy is imported here).
"""

__version__ = "0.1.0"

from contractile_gym import _numba_cache

_numba_cache.check()  # before any jitted module loads: a stale cache must not be used


def _register_envs() -> None:
    try:
        import gymnasium
    except ImportError:  # pragma: no cover - gymnasium is a dependency
        return
    specs = (
        ("ContractileCrawl-v0", "crawl:CrawlEnv", "vector:CrawlVectorEnv", 1000),
        ("ContractileJump-v0", "jump:JumpEnv", "vector:JumpVectorEnv", 500),
    )
    for env_id, entry, vector_entry, steps in specs:
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point=f"contractile_gym.envs.{entry}",
            vector_entry_point=f"contractile_gym.envs.{vector_entry}",
            max_episode_steps=steps,
        )


_register_envs()
