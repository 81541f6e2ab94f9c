"""Run configs: the paper's scenarios, agent configs and examples (YAML files only).

This folder installs as ``contractile_gym.configs`` (package data, see ``pyproject.toml``);
code finds its files through ``contractile_gym.resources``.
"""
