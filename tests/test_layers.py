"""The layers point one way: logic <- automata <- graphs <- analysis, llm, curriculum <- envs
<- rl <- cli; the library never imports the command line."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: package prefix -> layer (a module may import its own layer and those below it)
LAYERS = {
    "lgts.errors": 0, "lgts.io": 0, "lgts._lazy": 0, "lgts.resources": 0, "lgts.logic": 0,
    "lgts.automata": 1,
    "lgts.graphs": 2,
    "lgts.analysis": 3, "lgts.llm": 3, "lgts.curriculum": 3, "lgts.domain": 3,
    "lgts.loading": 3,
    "lgts.envs": 4,
    "lgts.rl": 5,
    "lgts.experiments": 5,
    "lgts.cli": 6, "lgts.__main__": 6,
}


def layer(module: str) -> int | None:
    best = None
    for prefix, level in LAYERS.items():
        if module == prefix or module.startswith(prefix + "."):
            if best is None or len(prefix) > len(best[0]):
                best = (prefix, level)
    return None if best is None else best[1]


def imports(path: Path) -> list[tuple[int, str]]:
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
    return [(line, name) for line, name in found if name == "lgts" or name.startswith("lgts.")]


MODULES = sorted(p for p in (ROOT / "lgts").rglob("*.py") if "__pycache__" not in p.parts)


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(ROOT)) for p in MODULES])
def test_imports_point_down_the_layers(path):
    name = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
    own = layer(name)
    if own is None:
        return  # the top-level package
    for line, target in imports(path):
        other = layer(target)
        if other is None:
            continue
        assert other <= own, f"{path.relative_to(ROOT)}:{line}: {name} imports {target}"
