"""The package's layers as the tree shows them: the physics model below the solver below the
speed machinery, no import circle anywhere, and no private name used outside its module."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("contractile_gym", "agents")  # agents/ installs as contractile_gym.agents
# a module of a layer may import only from the layers listed for it (and the stdlib, numpy, numba)
BELOW = {
    "contractile_gym.physics.model": ("contractile_gym.checks", "contractile_gym.physics.model"),
    "contractile_gym.physics.solver": ("contractile_gym.checks", "contractile_gym.physics.model",
                                       "contractile_gym.physics.solver"),
}


def _modules() -> dict[str, Path]:
    out = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            if package == "agents":
                name = "contractile_gym." + name
            out[name] = path
    return out


MODULES = _modules()


def _imports(name: str) -> list[tuple[str, list[str], int]]:
    """(module imported, names taken from it, line) for every import in the module, those
    inside functions included, resolved to the package's own modules."""
    path = MODULES[name]
    tree = ast.parse(path.read_text(), str(path))
    is_package = path.name == "__init__.py"
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, [], node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = name.split(".")[: len(name.split(".")) - node.level + is_package]
                base = ".".join(parts + ([base] if base else []))
            taken = [a.name for a in node.names]
            # "from package import module" imports the module, not the package's own names
            modules = [t for t in taken if f"{base}.{t}" in MODULES]
            out += [(f"{base}.{t}", [], node.lineno) for t in modules]
            if len(modules) < len(taken):
                out.append((base, [t for t in taken if t not in modules], node.lineno))
    return [(m, t, line) for m, t, line in out if m.split(".")[0] == "contractile_gym"]


def _own(module: str) -> str | None:
    while module and module not in MODULES:
        module = module.rpartition(".")[0]
    return module or None


@pytest.mark.parametrize("layer", sorted(BELOW))
def test_a_layer_imports_only_from_below(layer):
    wrong = []
    for name in MODULES:
        if name == layer or name.startswith(layer + "."):
            for module, _, line in _imports(name):
                if not any(module == ok or module.startswith(ok + ".") for ok in BELOW[layer]):
                    wrong.append(f"{name}:{line} imports {module}")
    assert not wrong, "\n".join(wrong)


def test_no_import_circle():
    """Module-level or not: a circle is a design knot even where a late import unties it."""
    graph = {name: set() for name in MODULES}
    for name in MODULES:
        for module, _, _ in _imports(name):
            target = _own(module)
            parent = name.rpartition(".")[0]
            # a package's __init__ importing its own submodules is the package, not a circle
            if target and target != name and target != parent:
                graph[name].add(target)
    index, low, stack, on_stack, circles = {}, {}, [], set(), []

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert not circles, circles


def test_no_private_name_crosses_a_module():
    wrong = []
    for name in MODULES:
        tree = ast.parse(MODULES[name].read_text())
        aliases = {}
        for module, taken, line in _imports(name):
            wrong += [f"{name}:{line} imports {module}.{t}" for t in taken
                      if t.startswith("_") and not t.startswith("__")
                      and f"{module}.{t}" not in MODULES]
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom | ast.Import):
                base = getattr(node, "module", None) or ""
                for a in node.names:
                    full = f"{base}.{a.name}" if base else a.name
                    if full in MODULES or a.name in MODULES:
                        aliases[a.asname or a.name.split(".")[-1]] = full
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and node.attr.startswith("_")
                    and not node.attr.startswith("__") and isinstance(node.value, ast.Name)
                    and node.value.id in aliases):
                wrong.append(f"{name}:{node.lineno} uses {node.value.id}.{node.attr}")
    assert not wrong, "\n".join(wrong)
