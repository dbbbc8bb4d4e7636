"""The documentation: the generated model-file reference, the gallery, the strict site build and
the README's quick start."""

import importlib.util
import inspect
import os
import re
import shutil
import site
import subprocess
import sys
from pathlib import Path

import pytest

from flexsat.model import SCHEMA
from flexsat.results.hdf5 import get_attrs

from helpers import EXAMPLES

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
EXAMPLE_NAMES = sorted(p.name.removesuffix(".toml") for p in EXAMPLES.iterdir()
                       if p.name.endswith(".toml"))


def gen_reference():
    spec = importlib.util.spec_from_file_location("gen_reference", DOCS / "gen_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def schema_table(heading):
    """The SCHEMA table name of a reference heading: [model] → model, [sections.NAME] →
    sections.*, [[beams]] → beams[]."""
    m = re.fullmatch(r"\[\[([\w.]+)\]\]|\[([\w.]+)\]", heading)
    assert m, f"not a TOML table heading: {heading!r}"
    if m[1]:
        return m[1] + "[]"
    return ".".join("*" if part == "NAME" else part for part in m[2].split("."))


def parse_reference(text):
    """{table: [keys]} of the reference page: its `## `[table]`` sections and the first cell of
    each row of their key tables."""
    tables, current = {}, None
    for line in text.splitlines():
        if line.startswith("## "):
            m = re.fullmatch(r"## `(.+)`", line)
            assert m, f"unexpected heading {line!r}"
            current = schema_table(m[1])
            assert current not in tables, f"table {current} twice"
            tables[current] = []
        elif line.startswith("| `") and current is not None:
            key = re.match(r"\| `([^`]+)` \|", line)[1]
            tables[current].append("*" if key == "NAME" else key)
    return tables


def test_reference_lists_exactly_the_schema_keys(tmp_path):
    page = gen_reference().generate(tmp_path / "reference.md")
    text = page.read_text(encoding="utf-8")
    tables = parse_reference(text)
    assert list(tables) == list(SCHEMA)
    for table, keys in SCHEMA.items():
        assert tables[table] == list(keys), table  # every key once, in SCHEMA's order
    header = gen_reference().toml_header
    for table, keys in SCHEMA.items():  # each row says what the Key says
        section = text.split(f"## `{header(table)}`\n", 1)[1]
        section = section.split("\n## ", 1)[0]
        for key, k in keys.items():
            name = "NAME" if key == "*" else key
            row = next(ln for ln in section.splitlines() if ln.startswith(f"| `{name}` |"))
            assert ("**required**" in row) == k.required, (table, key)
            for choice in k.choices:
                assert f'`"{choice}"`' in row, (table, key, choice)
            assert k.doc.replace("|", "\\|") in row, (table, key)


def test_every_example_has_a_gallery_page():
    nav = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    pages = {p.stem for p in (DOCS / "gallery").glob("*.md")} - {"index"}
    assert pages == set(EXAMPLE_NAMES), "one gallery page per shipped example, no other"
    index = (DOCS / "gallery" / "index.md").read_text(encoding="utf-8")
    for name in EXAMPLE_NAMES:
        text = (DOCS / "gallery" / f"{name}.md").read_text(encoding="utf-8")
        assert f"examples/{name}.toml" in text, name
        assert f"gallery/{name}.md" in nav, f"{name}: not in the nav of mkdocs.yml"
        assert f"({name}.md)" in index, f"{name}: not listed in gallery/index.md"
        figures = re.findall(r"!\[[^\]]*\]\(\.\./figures/([^)]+)\)", text)
        assert figures, f"{name}: no figure"
        for figure in figures:
            assert (DOCS / "figures" / figure).is_file(), (name, figure)


@pytest.fixture(scope="module")
def site_build(tmp_path_factory):
    """`mkdocs build --strict` of a copy of mkdocs.yml and docs/ (so that the hook regenerates
    the copy's reference): (the run, the copy's folder, the site's folder)."""
    try:
        import mkdocs  # noqa: F401
        import mkdocstrings  # noqa: F401
    except ImportError:
        pytest.skip("mkdocs or mkdocstrings is not installed (pip install '.[docs]')")
    tmp_path = tmp_path_factory.mktemp("docs")
    work = tmp_path / "src"
    work.mkdir()
    shutil.copy(ROOT / "mkdocs.yml", work / "mkdocs.yml")
    shutil.copytree(DOCS, work / "docs", ignore=shutil.ignore_patterns("__pycache__"))
    (work / "docs" / "reference.md").unlink(missing_ok=True)  # the hook must write it
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d",
                          str(tmp_path / "site")], cwd=work, capture_output=True, text=True,
                         check=False)
    return run, work, tmp_path / "site"


def test_docs_build_strictly(site_build):
    """`mkdocs build --strict`: no broken link or anchor, no page missing from the nav, no
    warning of mkdocstrings (the API page)."""
    run, work, site = site_build
    assert run.returncode == 0, run.stdout + run.stderr
    assert "WARNING" not in run.stderr, run.stderr
    assert (work / "docs" / "reference.md").read_text(encoding="utf-8") == \
        gen_reference().render()
    for page in ["index.html", "reference/index.html", "user-guide/index.html",
                 "troubleshooting/index.html", "gallery/index.html", "api/index.html"] + \
            [f"gallery/{name}/index.html" for name in EXAMPLE_NAMES]:
        assert (site / page).is_file(), page
    assert not list(site.rglob("*.py")), "scripts are not pages"


def defined_in(module):
    """The public functions and classes that `module` defines itself (not imports)."""
    return [name for name, obj in vars(module).items() if not name.startswith("_")
            and (inspect.isfunction(obj) or inspect.isclass(obj))
            and obj.__module__ == module.__name__]


def test_api_page_documents_every_public_name(site_build):
    """The API page (docs/api.md, generated by mkdocstrings) has an entry, the anchor
    `#MODULE.NAME`, for every name of flexsat.__all__, of flexsat.model.__all__ and
    flexsat.results.__all__ (or the same name in flexsat's), and for every public function and
    class of flexsat.section and flexsat.operating_point; its docstrings' Sphinx roles are
    rewritten (docs/griffe_roles.py)."""
    import flexsat
    import flexsat.model
    import flexsat.operating_point
    import flexsat.results
    import flexsat.section

    run, _, site = site_build
    assert run.returncode == 0, run.stdout + run.stderr
    page = (site / "api" / "index.html").read_text(encoding="utf-8")
    anchors = set(re.findall(r'id="(flexsat[\w.]*)"', page))
    missing = [f"flexsat.{name}" for name in flexsat.__all__ if f"flexsat.{name}" not in anchors]
    for module in (flexsat.model, flexsat.results):
        missing += [f"{module.__name__}.{name}" for name in module.__all__
                    if {f"{module.__name__}.{name}", f"flexsat.{name}"}.isdisjoint(anchors)]
    for module in (flexsat.section, flexsat.operating_point):
        missing += [f"{module.__name__}.{name}" for name in defined_in(module)
                    if f"{module.__name__}.{name}" not in anchors]
    assert not missing, f"not on the API page: {missing}"
    assert {"flexsat.section.tube", "flexsat.section.rectangle", "flexsat.section.Section.C",
            "flexsat.operating_point.linear_model_at"} <= anchors
    assert ":class:" not in page and ":func:" not in page and ":meth:" not in page


# --------------------------------------------------------------------------- README quick start
def quick_start():
    """The fenced bash commands of the README's "Quick start" section."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("\n## Quick start\n", 1)[1].split("\n## ", 1)[0]
    return [block.strip() for block in re.findall(r"```bash\n(.*?)```", section, re.DOTALL)]


def test_quick_start_has_two_one_line_commands():
    commands = quick_start()
    assert len(commands) == 2, commands
    assert all("\n" not in c for c in commands), commands
    index = (DOCS / "index.md").read_text(encoding="utf-8")
    assert all(f"```bash\n{c}\n```" in index for c in commands), "docs/index.md: not the README's"


def test_second_quick_start_command_is_what_ci_runs():
    ci = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()]
    assert quick_start()[1] in ci


def tracked_files():
    """The files a clone would have: tracked files and untracked, not ignored ones (the work in
    progress of this checkout), as they are in the working tree."""
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: cannot tell which files a clone would have")
    out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                         cwd=ROOT, capture_output=True, check=True).stdout
    return sorted({p for p in out.decode().split("\0") if p})


def test_first_quick_start_command_works_on_a_fresh_clone(tmp_path):
    """`pip install . && flexsat run examples/bend45.toml` in a copy of the repository's files,
    in a fresh virtual environment. The environment sees the packages of the one running the
    tests (--system-site-packages, and a .pth naming this interpreter's site directories, which
    in CI is a virtual environment itself), so that pip finds numpy & co. installed and only
    builds flexsat (fetching hatchling for its isolated build)."""
    first = quick_start()[0]
    clone = tmp_path / "clone"
    for name in tracked_files():
        source, target = ROOT / name, clone / name
        if not source.is_symlink() and not source.exists():
            continue  # deleted in the working tree
        target.parent.mkdir(parents=True, exist_ok=True)
        if source.is_symlink():
            target.symlink_to(os.readlink(source))
        else:
            shutil.copy2(source, target)
    assert not (clone / "examples" / "bend45.h5").exists()

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)],
                   check=True)
    bindir = venv / ("Scripts" if os.name == "nt" else "bin")
    python = bindir / "python"
    purelib = subprocess.run([python, "-c",
                              "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    here = [p for p in site.getsitepackages() + [site.getusersitepackages()] if Path(p).is_dir()]
    Path(purelib, "_test_env.pth").write_text("".join(f"{p}\n" for p in here))

    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env.update(VIRTUAL_ENV=str(venv), PATH=f"{bindir}{os.pathsep}{env.get('PATH', '')}",
               PIP_DISABLE_PIP_VERSION_CHECK="1")
    run = subprocess.run(["bash", "-c", first], cwd=clone, env=env, capture_output=True,
                         text=True, timeout=1200, check=False)
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-4000:]
    assert "results:" in run.stdout
    results = clone / "examples" / "bend45.h5"
    assert results.is_file()
    # the command ran the flexsat it installed, not the one of this checkout
    where = subprocess.run([python, "-c", "import flexsat; print(flexsat.__file__)"], cwd=clone,
                           env=env, capture_output=True, text=True, check=True).stdout
    assert Path(where.strip()).resolve().is_relative_to(venv.resolve()), where
    import h5py
    with h5py.File(results, "r") as f:
        assert get_attrs(f)["status"] == "complete"
        assert f["points/tip/position"][-1] == pytest.approx([15.80, 47.23, 53.37], abs=0.01)
