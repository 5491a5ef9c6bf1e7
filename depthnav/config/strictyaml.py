"""Strict YAML -> frozen dataclass loading, shared by curricula and worlds.

Every error names the file, the key path and what was expected, e.g.
``curricula/x.yaml: ppo.clip: expected a number, got 'big'``.
"""

from __future__ import annotations

import dataclasses
import re
import types
import typing
from pathlib import Path
from typing import Any, Literal, TypeVar, get_args, get_origin, get_type_hints

import yaml

from ..errors import ConfigError, not_a_file

T = TypeVar("T")


class Invalid(ValueError):
    """Raised by dataclass validation with the offending key (relative to that dataclass)."""

    def __init__(self, key: str, message: str):
        super().__init__(message)
        self.key = key
        self.message = message


def check(condition: bool, key: str, message: str) -> None:
    """Raise Invalid(key, message) unless condition holds (used in __post_init__)."""
    if not condition:
        raise Invalid(key, message)


class _Loader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys and reads 3e-4 as a float (YAML 1.1 reads a string)."""


def _construct_mapping(loader: _Loader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen: set = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key '{key}'", key_node.start_mark
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def load_yaml(path: Path) -> Any:
    """Read a YAML file strictly; any problem is a ConfigError naming the file."""
    problem = not_a_file(path, "a YAML file")
    if problem:
        raise ConfigError(problem)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not a UTF-8 text file (byte {exc.start}: {exc.reason}); expected YAML") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f" (line {mark.line + 1})" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{path}: malformed YAML{where}: {problem}") from None


def parse_scalar(text: str) -> Any:
    """Parse one --set value the way the YAML loader would."""
    return yaml.load(text, Loader=_Loader) if text.strip() else ""


def _describe(tp: Any) -> str:
    origin = get_origin(tp)
    if tp is bool:
        return "true or false"
    if tp is int:
        return "an integer"
    if tp is float:
        return "a number"
    if tp is str:
        return "a string"
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(tp))
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_describe(a) for a in get_args(tp) if a is not type(None)) + " or null"
    if origin in (tuple, list):
        return "a list"
    if dataclasses.is_dataclass(tp):
        return "a mapping"
    return str(tp)


def _convert(tp: Any, value: Any, key: str) -> Any:
    """Convert one YAML value to type tp, raising Invalid(key, ...) on a mismatch."""
    origin = get_origin(tp)
    bad = Invalid(key, f"expected {_describe(tp)}, got {value!r}")
    if origin in (typing.Union, types.UnionType):
        args = [a for a in get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return _convert(args[0], value, key)
    if tp is bool:
        if not isinstance(value, bool):
            raise bad
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise bad
        return value
    if origin is Literal:
        if value not in get_args(tp):
            raise bad
        return value
    if origin in (tuple, list):
        if not isinstance(value, list):
            raise bad
        args = get_args(tp)
        if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v, f"{key}[{i}]") for i, v in enumerate(value))
        if origin is tuple:
            if len(value) != len(args):
                raise Invalid(key, f"expected a list of {len(args)} values, got {value!r}")
            return tuple(_convert(a, v, f"{key}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
        return [_convert(args[0], v, f"{key}[{i}]") for i, v in enumerate(value)]
    if dataclasses.is_dataclass(tp):
        return _build(tp, value, key)
    raise TypeError(f"unsupported config type {tp}")


def _build(cls: type[T], data: Any, prefix: str) -> T:
    join = (lambda k: f"{prefix}.{k}") if prefix else (lambda k: k)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise Invalid(prefix or "(top level)", f"expected a mapping, got {data!r}")
    hints = get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = [k for k in data if k not in fields]
    if unknown:
        raise Invalid(join(str(unknown[0])), f"unknown key (known: {', '.join(fields)})")
    kwargs = {}
    for name, field in fields.items():
        if name in data:
            kwargs[name] = _convert(hints[name], data[name], join(name))
        elif field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
            raise Invalid(join(name), f"missing key (expected {_describe(hints[name])})")
    try:
        return cls(**kwargs)
    except Invalid as exc:
        raise Invalid(join(exc.key), exc.message) from None


def build(cls: type[T], data: Any, source: str | Path) -> T:
    """Build dataclass cls from parsed YAML data; errors become ConfigError naming source."""
    try:
        return _build(cls, data, "")
    except Invalid as exc:
        raise ConfigError(f"{source}: {exc.key}: {exc.message}") from None


def set_path(data: dict, dotted: str, value: Any, source: str) -> None:
    """Apply one --set override, e.g. ``ppo.clip=0.1`` or ``stages.0.world=maze``."""
    parts = dotted.split(".")
    node: Any = data
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise ConfigError(f"{source}: --set {dotted}: no list item '{part}'")
            if last:
                node[int(part)] = value
            else:
                node = node[int(part)]
        elif isinstance(node, dict):
            if last:
                node[part] = value
            else:
                node = node.setdefault(part, {})
        else:
            raise ConfigError(f"{source}: --set {dotted}: '{'.'.join(parts[:i])}' is not a mapping")


def apply_overrides(data: dict, items: list[str], source: str, sections: tuple[str, ...] | None = None) -> None:
    """Apply --set KEY=VALUE items in order; `sections` limits which top-level keys may change."""
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or (sections is not None and key.split(".")[0] not in sections):
            allowed = "KEY=VALUE" if sections is None else ", ".join(f"{s}.*" for s in sections[:-1]) + \
                f" or {sections[-1]}.* KEY=VALUE"
            raise ConfigError(f"--set {item}: expected {allowed}")
        set_path(data, key, parse_scalar(value), source)


EXTENDS = "extends"  # a config file's base: `extends: teacher-wall.yaml` (relative to the file), then its own keys


def load_mapping(path: Path, _seen: tuple[Path, ...] = ()) -> dict:
    """A config file's top-level mapping with its `extends:` chain resolved: the base file's mapping, then this
    file's keys merged in (a mapping merges key by key, anything else, lists included, replaces). So a variant
    recipe is its diff against the one it varies."""
    data = load_yaml(path)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level")
    if EXTENDS not in data:
        return data
    base = data.pop(EXTENDS)
    if not isinstance(base, str) or not base:
        raise ConfigError(f"{path}: {EXTENDS}: expected the path of the base file, got {base!r}")
    base_path = (path.parent / base).resolve()
    if base_path in _seen or base_path == path.resolve():
        raise ConfigError(f"{path}: {EXTENDS}: {base} extends itself (a cycle)")
    return _merge(load_mapping(base_path, (*_seen, path.resolve())), data)


def _merge(base: dict, top: dict) -> dict:
    merged = dict(base)
    for key, value in top.items():
        merged[key] = _merge(merged[key], value) if isinstance(value, dict) and isinstance(merged.get(key), dict) else value
    return merged


def load_with_overrides(cls: type[T], path: Path, overrides: list[str]) -> T:
    """A YAML file of dataclass cls (empty is all defaults; `extends:` resolved), with --set KEY=VALUE overrides
    applied first."""
    data = load_mapping(path)
    apply_overrides(data, overrides, str(path))
    return build(cls, data, path)


def to_dict(obj: Any) -> Any:
    """A dataclass tree as plain YAML-able data (tuples become lists)."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    return obj
