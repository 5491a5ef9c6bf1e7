"""The package's one layer order, walked over every import (late imports inside functions included):
errors, data and files, then runtime, config, sim, envs, rl, evaluation, ros2, cli. No module imports one of a higher layer,
and no two modules import each other, directly or round a longer cycle."""

from __future__ import annotations

import ast
from pathlib import Path

import depthnav

PACKAGE = Path(depthnav.__file__).parent
LAYERS = ["errors", "data", "files", "runtime", "config", "sim", "envs", "rl", "evaluation", "ros2", "cli"]


def _module(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, module) of every depthnav module this file imports (`from x import name` counts x.name when that
    is a module of the package, else x)."""
    module = _module(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.append((node.lineno, sub if _file(sub) else base))
    return [(line, name) for line, name in found if name == "depthnav" or name.startswith("depthnav.")]


def _file(module: str) -> Path | None:
    rel = Path(*module.split(".")[1:]) if "." in module else Path()
    for candidate in (PACKAGE / rel.with_suffix(".py"), PACKAGE / rel / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _layer(module: str) -> int | None:
    parts = module.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else None


def _graph() -> dict[str, list[tuple[int, str]]]:
    return {_module(f): _imports(f) for f in sorted(PACKAGE.rglob("*.py"))}


def test_no_import_runs_up_the_layers():
    upward = [f"{mod}:{line} imports {target}" for mod, targets in _graph().items() for line, target in targets
              if _layer(mod) is not None and _layer(target) is not None and _layer(target) > _layer(mod)]
    assert not upward, "\n".join(upward)


def test_no_import_cycle():
    graph = {mod: {t for _, t in targets if t != mod and t != "depthnav"} for mod, targets in _graph().items()}
    state: dict[str, int] = {}
    cycles = []

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                cycles.append(" -> ".join(path[path.index(nxt):] + [nxt]) if nxt in path else f"{node} -> {nxt}")
            elif nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = 2

    for mod in sorted(graph):
        if mod not in state:
            visit(mod, [mod])
    assert not cycles, "\n".join(cycles)


def test_the_walk_sees_late_imports():
    """The walk is not vacuous: it finds a function-level import and a relative one of a known module."""
    graph = _graph()
    assert ("depthnav.envs.env" in {t for _, t in graph["depthnav.envs.spec"]})  # EnvSpec.make's late import
    assert any(t == "depthnav.config.schema" for _, t in graph["depthnav.sim.worldgen"])
    assert _layer("depthnav.cli") > _layer("depthnav.evaluation.sweep") > _layer("depthnav.rl.train")
