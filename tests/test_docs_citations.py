"""Every code citation in docs/*.md names something that exists.

The docs cite code as `` `module.py: name` `` or `` `module.py: name, other` `` (a name may
be ``Class.member``, end in ``(...)`` for its arguments, or end in ``*`` for a family of
constants such as ``COUNT_*``).  A bare file name is looked up among the modules of
``contractile_gym/`` and ``agents/`` (wherever in their subfolders it lives); a path with a
folder (``physics/solver/borrow.py``, ``tests/test_scenarios.py``) is relative to the
repository, to ``contractile_gym/`` or to ``contractile_gym/physics/``.  The name must be
defined in that module (a function, class or assignment, not an import), so a rename or a
move that the docs missed fails here.
"""

from __future__ import annotations

import ast
import re
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted((ROOT / "docs").glob("*.md"))
CODE_ROOTS = (ROOT / "contractile_gym", ROOT / "agents")
# a cited path is relative to one of these (physics.md: to the package's physics/ folder
# unless a path is given)
PATH_BASES = (ROOT, ROOT / "contractile_gym", ROOT / "contractile_gym" / "physics")
# `file.py: name, name2`; the span may wrap onto the next line of the Markdown source
CITATION = re.compile(r"`([\w./]+\.py):\s+([^`]+)`")
# physics.md's description of the notation itself
NOTATION = ("module.py", "function")


def citations() -> list[tuple[str, int, str, str]]:
    """(doc, line, file, name) for every name of every citation in docs/*.md."""
    out = []
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        for m in CITATION.finditer(text):
            if (m.group(1), m.group(2)) == NOTATION:
                continue
            line = text.count("\n", 0, m.start()) + 1
            for name in re.split(r",(?![^()]*\))", m.group(2)):  # not inside (...)
                out.append((doc.name, line, m.group(1), " ".join(name.split())))
    return out


def modules(cited: str) -> list[Path]:
    """The files a cited path can mean (see the module docstring)."""
    if "/" in cited:
        return [p for p in (base / cited for base in PATH_BASES) if p.is_file()]
    return sorted(p for base in CODE_ROOTS for p in base.rglob(cited))


def _names_of(body: list[ast.stmt]) -> dict[str, list[ast.stmt]]:
    """Names a block defines, each with the bodies of the classes among them."""
    out: dict[str, list[ast.stmt]] = {}
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            out[node.name] = []
        elif isinstance(node, ast.ClassDef):
            out[node.name] = node.body
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for target in targets:
                for leaf in ast.walk(target):
                    if isinstance(leaf, ast.Name):
                        out[leaf.id] = []
    return out


@cache
def defined(path: Path) -> dict[str, list[ast.stmt]]:
    return _names_of(ast.parse(path.read_text(encoding="utf-8")).body)


def exists(path: Path, name: str) -> bool:
    """Whether ``name`` (``f``, ``Class.member``, ``PREFIX_*``) is defined in ``path``."""
    parts = name.split(".")
    scope = defined(path)
    for i, part in enumerate(parts):
        if part.endswith("*") and i == len(parts) - 1:
            return any(n.startswith(part[:-1]) for n in scope)
        if part not in scope:
            return False
        if i < len(parts) - 1:
            scope = _names_of(scope[part])
    return True


CITED = citations()


def test_the_docs_cite_code():
    """The pattern finds the citations (physics.md alone has dozens)."""
    assert sum(1 for c in CITED if c[0] == "physics.md") > 50
    assert {c[2] for c in CITED} >= {"dynamics.py", "integrator.py", "batch.py"}


@pytest.mark.parametrize("doc, line, cited, name", CITED,
                         ids=[f"{d}:{n}:{f}:{x}" for d, n, f, x in CITED])
def test_the_cited_name_exists(doc, line, cited, name):
    files = modules(cited)
    assert files, f"docs/{doc}:{line} cites {cited}, which is no module of the repository"
    bare = name.split("(", 1)[0].strip()
    assert re.fullmatch(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*\*?", bare), (
        f"docs/{doc}:{line}: `{cited}: {name}` does not name a function, class or constant")
    assert any(exists(f, bare) for f in files), (
        f"docs/{doc}:{line} cites `{cited}: {bare}`, which "
        f"{', '.join(str(f.relative_to(ROOT)) for f in files)} does not define")


def test_a_renamed_function_is_caught(tmp_path):
    """The check fails on what it should: a name a module does not define, a class member
    that is not there, an imported name, a constant family with no member."""
    module = tmp_path / "m.py"
    module.write_text("from os import path\nCOUNT_A = 1\n\n\nclass C:\n    x = 1\n\n"
                      "    def f(self):\n        pass\n\n\ndef g():\n    pass\n")
    assert exists(module, "g") and exists(module, "C.f") and exists(module, "C.x")
    assert exists(module, "COUNT_*") and exists(module, "C")
    assert not exists(module, "_g") and not exists(module, "C.y")
    assert not exists(module, "path") and not exists(module, "STATUS_*")
    assert not exists(module, "g.f")
