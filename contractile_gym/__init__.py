"""contractile_gym: a soft contractile body crawling and jumping on a hard support.

Layers (each imports only those before it):
``contractile_gym.physics`` (numba core, no gym) -> ``simulate`` / ``cli``.
"""

__version__ = "0.1.0"
