"""contractile_gym: a soft contractile body crawling and jumping on a hard support.

Layers (each imports only those before it):
``contractile_gym.physics`` (numba core, no gym) -> ``simulate`` / ``cli``;
``contractile_gym.envs`` (Gymnasium environments) -> ``rendering`` (pygame, on demand).

Importing the package registers its tasks with Gymnasium (``ContractileCrawl-v0``,
``ContractileJump-v0``, ...): each task module (``contractile_gym/envs/<task>.py``)
registers itself; so do the tasks of installed packages that declare an entry point in
the ``contractile_gym.tasks`` group (docs/envs.md, "Your own task").
"""

__version__ = "0.1.0"

from contractile_gym import _numba_cache

_numba_cache.check()  # before any jitted module loads: a stale cache must not be used


def _register_envs() -> None:
    from contractile_gym.envs.registry import load_plugin_tasks, register_builtin_tasks

    register_builtin_tasks()
    load_plugin_tasks()


_register_envs()
