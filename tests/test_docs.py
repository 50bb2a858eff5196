"""The documentation site: it builds with ``mkdocs build --strict``, its API reference holds
every public name of ``geosem_jax`` and ``solvers``, and every Python example in it runs.

The site's toolchain (mkdocs, material, mkdocstrings) is part of the ``test`` extra.
"""

import importlib
import inspect
import json
import re
import subprocess
import sys
import types
import zlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
FENCE = re.compile(r"^```python\s*$")


def _public_names(package: str) -> list[str]:
    """Every name of ``dir(package)`` without a leading underscore, except modules and objects
    from outside the package (``import jax`` or ``from typing import Any`` in its façade)."""
    module = importlib.import_module(package)
    root = package.split(".")[0]
    names = []
    for name in dir(module):
        value = getattr(module, name)
        if name.startswith("_"):
            continue
        origin = value.__name__ if isinstance(value, types.ModuleType) else None
        origin = origin or getattr(value, "__module__", None) or root
        if origin == root or origin.startswith(root + "."):
            names.append(name)
    return names


def _inventory(site: Path) -> set[str]:
    """The object names of a built site's Sphinx inventory (``objects.inv``)."""
    data = (site / "objects.inv").read_bytes()
    header_end = 0
    for _ in range(4):  # four header lines, then the zlib stream
        header_end = data.index(b"\n", header_end) + 1
    lines = zlib.decompress(data[header_end:]).decode().splitlines()
    return {line.split(" ", 1)[0] for line in lines}


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("site")
    result = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-d", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**_env(), "NO_MKDOCS_2_WARNING": "1"},
    )
    assert result.returncode == 0, f"mkdocs build --strict failed:\n{result.stderr}"
    return out


def _env() -> dict[str, str]:
    import os

    path = os.environ.get("PYTHONPATH", "")
    return {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{path}" if path else str(ROOT)}


@pytest.mark.parametrize("package", ["geosem_jax", "solvers", "geosem_jax.interop"])
def test_every_public_name_is_in_the_api_reference(site: Path, package: str) -> None:
    documented = _inventory(site)
    missing = [n for n in _public_names(package) if f"{package}.{n}" not in documented]
    assert not missing, f"public names of {package} missing from the API reference: {missing}"


def _public_members(package: str) -> list[str]:
    """``package.Class.member`` for every public method and property of every public class
    (inherited ones included), as a user reads them from ``dir``."""
    module = importlib.import_module(package)
    members = []
    for name in _public_names(package):
        value = getattr(module, name)
        if not isinstance(value, type) or issubclass(value, BaseException):
            continue
        for member in dir(value):
            if member.startswith("_"):
                continue
            attribute = inspect.getattr_static(value, member)
            origin = next((c for c in value.__mro__ if member in vars(c)), None)
            if origin is None or not origin.__module__.startswith(package.split(".")[0]):
                continue  # from object, NamedTuple, Mapping, …: not ours to document
            if callable(attribute) or isinstance(attribute, property | classmethod | staticmethod):
                members.append(f"{package}.{name}.{member}")
    return members


@pytest.mark.parametrize("package", ["geosem_jax", "solvers", "geosem_jax.interop"])
def test_every_public_member_is_in_the_api_reference(site: Path, package: str) -> None:
    documented = _inventory(site)
    missing = [n for n in _public_members(package) if n not in documented]
    assert not missing, f"public members of {package} missing from the API reference: {missing}"


def test_the_reference_holds_the_names_users_look_up_and_no_private_one(site: Path) -> None:
    documented = _inventory(site)
    for name in (
        "geosem_jax.SE3.compose",
        "geosem_jax.SE3.identity",
        "geosem_jax.SE3.right_jacobian",
        "geosem_jax.SO3.exp",
        "geosem_jax.KinematicTree.jacobian",
        "solvers.solve_ik",
        "solvers.IKOptions",
    ):
        assert name in documented, name
    private = sorted(n for n in documented if any(p.startswith("_") for p in n.split(".")))
    assert not private, f"private names in objects.inv: {private[:10]}"


def test_no_docstring_role_is_printed_as_text(site: Path) -> None:
    """Docstrings cross-reference with Markdown references, which the site renders as links;
    a reST role (``:class:`X` ``) would be printed literally."""
    role = re.compile(r":(class|func|meth|attr|data|mod|obj|exc):(`|<code>)")
    printed = {
        str(page.relative_to(site)): len(role.findall(page.read_text()))
        for page in site.rglob("*.html")
    }
    assert not {page: n for page, n in printed.items() if n}, printed


def test_the_front_page_shows_the_main_jobs_plot(site: Path) -> None:
    index = (site / "index.html").read_text()
    assert 'src="assets/spray.png"' in index
    assert (site / "assets" / "spray.png").stat().st_size > 10_000


def _blocks(page: Path) -> list[tuple[int, str]]:
    """The ``python`` code blocks of a page: (line, code)."""
    lines = page.read_text().splitlines()
    blocks = []
    i = 0
    while i < len(lines):
        if FENCE.match(lines[i]):
            end = next(j for j in range(i + 1, len(lines)) if lines[j].startswith("```"))
            blocks.append((i + 1, "\n".join(lines[i + 1 : end])))
            i = end
        i += 1
    return blocks


_RUNNER = """
import json, sys, traceback
blocks = json.loads(sys.stdin.read())
namespace = {"__name__": "__docs__"}
for line, code in blocks:
    try:
        exec(compile(code, f"block at line {line}", "exec"), namespace)
    except BaseException:
        print(f"FAILED line {line}:")
        traceback.print_exc(file=sys.stdout)
        sys.exit(1)
"""

PAGES = sorted(p.name for p in DOCS.glob("*.md") if _blocks(p))


@pytest.mark.parametrize("page", PAGES)
def test_every_python_example_of_the_docs_runs(page: str) -> None:
    """The ``python`` blocks of a page run in order in one namespace, in a fresh process."""
    blocks = _blocks(DOCS / page)
    result = subprocess.run(
        [sys.executable, "-c", _RUNNER],
        input=json.dumps(blocks),
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=_env(),
    )
    assert result.returncode == 0, f"{page}:\n{result.stdout}\n{result.stderr}"
