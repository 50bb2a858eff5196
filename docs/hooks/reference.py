"""MkDocs hook: the API reference, generated from the packages' exports at build time.

For each package in `PACKAGES`, a page ``reference/<package>.md`` lists one
mkdocstrings block (``::: package.Name``) per public name (see `public_names`).
A public submodule (``geosem_jax.testing``) gets a page of its own, built the same way. So a
name another module adds to a façade ``__init__.py`` appears in the reference with no edit
here; ``tests/test_docs.py`` checks that against the built site's ``objects.inv``.
"""

import importlib
import inspect
import types
import zlib
from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files

PACKAGES = ("geosem_jax", "solvers", "geosem_jax.interop")
"""The documented packages, in the order of the reference's navigation."""


def public_names(module: types.ModuleType) -> list[str]:
    """The public names of ``module``: its ``__all__`` if it has one, else every name of
    ``dir(module)`` without a leading underscore whose object comes from the module — for a
    package (a façade ``__init__.py``) from anywhere inside the top-level package, for a plain
    module from the module itself (so ``from typing import Any`` adds nothing)."""
    names = getattr(module, "__all__", None)
    if names is not None:
        return list(names)
    own = module.__name__ if not hasattr(module, "__path__") else module.__name__.split(".")[0]

    def keep(value: Any) -> bool:
        if isinstance(value, types.ModuleType):
            return value.__name__.startswith(module.__name__ + ".")
        origin = getattr(value, "__module__", None)
        return origin is None or origin == own or origin.startswith(own + ".")

    return [n for n in dir(module) if not n.startswith("_") and keep(getattr(module, n))]


def _kind(value: Any) -> str:
    if isinstance(value, types.ModuleType):
        return "Modules"
    if inspect.isclass(value):
        return "Exceptions and warnings" if issubclass(value, BaseException) else "Classes"
    return "Functions" if callable(value) else "Constants"


def _page(module_name: str) -> tuple[str, list[str]]:
    """The Markdown of one module's reference page, and its public submodules."""
    module = importlib.import_module(module_name)
    lines = [
        f"::: {module_name}",
        "    options:",
        "      members: false",
        "      heading_level: 1",
        "      show_root_full_path: true",
        "",
    ]
    groups: dict[str, list[str]] = {}
    for name in public_names(module):
        groups.setdefault(_kind(getattr(module, name)), []).append(name)
    submodules = []
    for kind in ("Classes", "Functions", "Exceptions and warnings", "Constants", "Modules"):
        if kind not in groups:
            continue
        lines += [f"## {kind}", ""]
        for name in sorted(groups[kind], key=str.lower):
            if kind == "Modules":
                submodule = getattr(module, name).__name__
                submodules.append(submodule)
                lines += [f"- [`{module_name}.{name}`]({submodule}.md)", ""]
            else:
                lines += [f"::: {module_name}.{name}", ""]
    return "\n".join(lines), submodules


def reference_pages() -> dict[str, str]:
    """``{"reference/<module>.md": markdown}`` for every package and public submodule."""
    pages: dict[str, str] = {}
    pending = list(PACKAGES)
    while pending:
        name = pending.pop(0)
        if f"reference/{name}.md" in pages:
            continue
        pages[f"reference/{name}.md"], submodules = _page(name)
        pending += submodules
    return pages


_PAGES: dict[str, str] = {}


def on_config(config: Any) -> Any:
    """Generate the pages and list them under the nav's ``API reference`` entry."""
    _PAGES.clear()
    _PAGES.update(reference_pages())
    entries = [{uri[len("reference/") : -len(".md")]: uri} for uri in _PAGES]
    for item in config.nav or []:
        if isinstance(item, dict) and "API reference" in item:
            item["API reference"] = entries
    return config


def on_files(files: Files, config: Any) -> Files:
    """Add the generated reference pages to the site's files."""
    for uri, content in _PAGES.items():
        files.append(File.generated(config, uri, content=content))
    return files


def _is_private(name: str) -> bool:
    return any(part.startswith("_") for part in name.split("."))


def on_post_build(config: Any) -> None:
    """Drop private paths from the site's ``objects.inv``.

    mkdocstrings registers each documented object under its public path
    (``geosem_jax.SE3``) and under the module that defines it (``geosem_jax._se3.SE3``); only
    the public one is API, so only it goes into the inventory other sites link against.
    """
    path = Path(config["site_dir"]) / "objects.inv"
    if not path.exists():
        return
    data = path.read_bytes()
    header_end = 0
    for _ in range(4):  # four header lines, then the zlib stream
        header_end = data.index(b"\n", header_end) + 1
    lines = zlib.decompress(data[header_end:]).decode().splitlines(keepends=True)
    kept = [line for line in lines if not _is_private(line.split(" ", 1)[0])]
    path.write_bytes(data[:header_end] + zlib.compress("".join(kept).encode()))
