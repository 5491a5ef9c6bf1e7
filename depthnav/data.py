"""Where the shipped worlds, curricula and checkpoints are: in a source checkout, the top-level
worlds/, curricula/ and checkpoints/ folders; in an installed wheel, the same files packaged as
depthnav/_data/<folder> (pyproject.toml maps the top-level folders there at build time)."""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def shipped(path: Path, folder: str) -> Path:
    """`path` if it exists, else the shipped file of that name in `folder` (so `curricula/paper.yaml`, or just
    `paper`, works from an installed wheel too); a missing file stays `path`, for the caller's error."""
    path = Path(path)
    if path.exists():
        return path
    for candidate in (data_dir(folder) / path.name, data_dir(folder) / f"{path.name}.yaml"):
        if candidate.is_file():
            return candidate
    return path


def data_dir(name: str) -> Path:
    """The folder `name` (worlds, curricula or checkpoints) of this installation."""
    checkout = _PACKAGE.parent / name
    if checkout.is_dir():
        return checkout
    return _PACKAGE / "_data" / name
