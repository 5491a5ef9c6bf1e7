"""The docs cannot drift: every repository path and every `depthnav ...` command quoted in README.md and docs/
exists and parses against the typer app, docs/commands.md names every command and option the app has, links
resolve, and checkpoints/MANIFEST.json lists the shipped files with their true sha256."""

from __future__ import annotations

import hashlib
import json
import re
import shlex
from pathlib import Path

import pytest
import typer.main

from depthnav.cli import app

REPO = Path(__file__).resolve().parent.parent
DOCS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md")), REPO / "results" / "README.md",
        REPO / "curricula" / "experiments" / "README.md"]
TOP = ("depthnav", "curricula", "checkpoints", "results", "docs", "worlds", "sweeps", "tests", "scripts", ".ci")
PATH = re.compile(rf"^(?:{'|'.join(re.escape(t) for t in TOP)})/[\w./-]*[\w/]$|^(?:Makefile|pyproject\.toml)$")
PLACEHOLDER = re.compile(r"^[A-Z][A-Z0-9_]*(\.[a-z]+|\.\.\.)?$")  # CURRICULUM, RUN_DIR, REPORT.json, CKPT..., KEY
GYM_ID = re.compile(r"^depthnav/[A-Z]\w*-v\d+$")  # depthnav/Maze-v0 is a Gymnasium id, not a path
OUTPUT_OPTIONS = {"--out", "--run-dir", "--png", "--plot", "--video"}  # what a command writes need not exist yet


def _commands() -> dict:
    root = typer.main.get_command(app)
    ctx = root.make_context("depthnav", [], resilient_parsing=True)
    found = {}
    for name in root.list_commands(ctx):
        cmd = root.get_command(ctx, name)
        subs = getattr(cmd, "commands", None)
        if subs:
            found.update({f"{name} {sub}": c for sub, c in subs.items()})
        else:
            found[name] = cmd
    return found


COMMANDS = _commands()


def _text(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def _quoted_commands(text: str) -> list[tuple[str, bool]]:
    """(command, whole) of every `depthnav ...` in backticks (a mention in prose: its subcommand, options and paths
    are checked) and of every indented line that starts with depthnav (a command to run: it must parse whole)."""
    found = [(m.group(1), False) for m in re.finditer(r"`(depthnav [^`]+)`", text)]
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("depthnav ") and line.startswith("    "):
            found.append((s.split("  #")[0].strip(), True))
    return found


def _quoted_paths(text: str) -> list[str]:
    paths = []
    for m in re.finditer(r"`([^`\s]+)`", text):
        token = m.group(1).rstrip(".,:;)")
        if PATH.match(token) and not any(ch in token for ch in "<>{}*") and not GYM_ID.match(token):
            paths.append(token)
    return paths


def _split(command: str) -> tuple[str, list[str]]:
    words = shlex.split(command.replace("\\|", "|"))[1:]
    name = " ".join(words[:2]) if " ".join(words[:2]) in COMMANDS else words[0]
    return name, words[len(name.split()):]


def _check_command(command: str, whole: bool = True) -> list[str]:
    """Problems of one quoted command: unknown subcommand or option, a repository input path that does not exist,
    or (a whole command without placeholders) a parse the app refuses."""
    name, args = _split(command)
    if name not in COMMANDS:
        return [f"{command}: no subcommand '{name}'"]
    cmd = COMMANDS[name]
    options = {"--help"} | {o for p in cmd.params for o in (*p.opts, *p.secondary_opts) if o.startswith("-")}
    problems, synopsis, previous = [], False, None
    for arg in args:
        bare = arg.strip("[]").split("=")[0]
        if arg.startswith(("[", "-")) and bare.startswith("--"):
            for option in bare.split("/"):
                if option not in options:
                    problems.append(f"{command}: {name} has no option {option}")
        elif arg == "..." or any(ch in arg for ch in "[]|") or PLACEHOLDER.match(arg.split("=")[0]):
            synopsis = True
        elif PATH.match(arg) and previous not in OUTPUT_OPTIONS and not (REPO / arg).exists() \
                and not any(ch in arg for ch in "<>{}*"):
            problems.append(f"{command}: {arg} does not exist")
        previous = bare if bare.startswith("--") else None
    if whole and not synopsis and not problems:
        try:
            cmd.make_context(name, list(args))
        except Exception as exc:  # typer's click: a usage error (missing argument, bad value, unknown option)
            message = exc.format_message() if hasattr(exc, "format_message") else str(exc).splitlines()[0]
            problems.append(f"{command}: {message}")
    return problems


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(REPO)))
def test_every_quoted_command_parses(doc):
    problems = [p for command, whole in _quoted_commands(_text(doc)) for p in _check_command(command, whole)]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(REPO)))
def test_every_quoted_path_and_link_exists(doc):
    text = _text(doc)
    missing = [p for p in _quoted_paths(text) if not (REPO / p).exists()]
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
        if not target.startswith("http") and not (doc.parent / target).exists():
            missing.append(f"link {target}")
    assert not missing, f"{doc.name}: " + ", ".join(missing)


def test_the_command_reference_names_every_command_and_option():
    reference = _text(REPO / "docs" / "commands.md")
    missing = []
    for name, cmd in COMMANDS.items():
        section = re.search(rf"^## {re.escape(name)}\b.*?(?=^## |\Z)", reference, re.M | re.S)
        if not section:
            missing.append(f"section '## {name}'")
            continue
        for p in cmd.params:
            if p.param_type_name == "option" and not any(o in section.group(0) for o in p.opts):
                missing.append(f"{name} {p.opts[0]}")
    assert not missing, "docs/commands.md lacks: " + ", ".join(missing)


def test_the_checks_are_not_vacuous():
    """A wrong option, a missing path and a bad value are caught; the README quotes commands and paths at all."""
    assert _check_command("depthnav eval --wrold unseen")
    assert _check_command("depthnav eval --checkpoint checkpoints/nothing-here.pt")
    assert _check_command("depthnav eval --episodes many")
    assert not _check_command("depthnav eval --world unseen --episodes 200 --workers 2")
    readme = _text(REPO / "README.md")
    assert len(_quoted_commands(readme)) >= 5 and len(_quoted_paths(readme)) >= 5
    assert len(readme.splitlines()) <= 250


def test_the_manifest_lists_every_shipped_policy_with_its_sha256():
    manifest = json.loads(_text(REPO / "checkpoints" / "MANIFEST.json"))
    listed = {f["file"]: f for f in manifest["files"]}
    assert set(listed) == {p.name for p in (REPO / "checkpoints").glob("*.pt")}
    for name, entry in listed.items():
        assert hashlib.sha256((REPO / "checkpoints" / name).read_bytes()).hexdigest() == entry["sha256"], name
        for command in entry["commands"]:
            assert not _check_command(command.replace("checkpoints/student.pt.new", "runs/student.pt")), command
        for figures in entry.get("held_out", {}).values():
            assert (REPO / figures["report"]).is_file()
            assert json.loads(_text(REPO / figures["report"]))["success_rate"] == pytest.approx(figures["success"], abs=1e-3)
