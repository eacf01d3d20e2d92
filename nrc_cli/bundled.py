"""The chapter that travels with the package: the suite (``experiments.yaml``) and its configs,
shipped as package data (``nrc_cli/chapter/``; in the repository it links to the root's
``experiments.yaml`` and ``configs/``). ``nrc run`` with no path runs this suite; ``nrc init DIR``
copies it to edit."""

from __future__ import annotations

from pathlib import Path

from nrc_cli.errors import UsageError
from nrc_cli.files import folder_inside, write_inside

CHAPTER = Path(__file__).resolve().parent / "chapter"


def suite_path() -> Path:
    """The bundled suite; its ``config:`` entries resolve inside the package, beside it."""
    path = CHAPTER / "experiments.yaml"
    if not path.is_file():
        raise UsageError(f"the bundled suite is missing from this installation ({path}); reinstall nrc")
    return path


def files() -> list[Path]:
    """The bundled suite and configs, relative to the chapter's folder."""
    configs = (CHAPTER / "configs").resolve()
    found = sorted(p.relative_to(configs) for p in configs.rglob("*") if p.is_file() and p.suffix in (".yaml", ".txt"))
    return [Path("experiments.yaml"), *(Path("configs") / p for p in found)]


def init(target: Path) -> list[Path]:
    """Copy the bundled suite and its configs into ``target`` (created if need be), to edit and
    run there (``nrc run DIR/experiments.yaml``). Refuses, before writing anything, if any of
    the files is already there: nothing a user saved is overwritten."""
    suite_path()
    names = files()
    if target.exists() and not target.is_dir():
        raise UsageError(f"nrc init {target}: it is a file, not a folder")
    there = [n for n in names if (target / n).exists()]
    if there:
        listed = ", ".join(str(n) for n in there[:3]) + (f" and {len(there) - 3} more" if len(there) > 3 else "")
        raise UsageError(f"nrc init {target}: {listed} already there; choose an empty folder (nothing was written)")
    # every folder first, each inside target whatever links were planted there: a refusal writes nothing
    folders = {name.parent: folder_inside(target, *name.parent.parts) for name in names}
    return [write_inside(folders[name.parent], name.name, (CHAPTER / name).read_bytes()) for name in names]
