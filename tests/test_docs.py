"""The documentation site (docs/, built by ``make docs``) stays true to the code.

- every tutorial runs as written: its files (code blocks with a ``:caption:`` file name) are written, its
  ``bash`` blocks run with the venv's commands on PATH, its ``python`` blocks run in one namespace, in the
  page's order, in a scratch folder; the test then checks the numbers the page talks about;
- the API reference has an ``automodule`` for every module of ``workflow/epd``;
- the command-line reference is what the parsers generate now;
- the site's optional toctree entries take the pages that exist (others' pages join when merged).
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
BIN = Path(sys.executable).parent
FENCE = re.compile(r"^```(\{code-block\} (?P<lang>\w+)\n:caption: (?P<file>\S+)\n\n|(?P<run>bash|python)\n)(?P<body>.*?)^```",
                   re.S | re.M)


def run_page(page: Path, workdir: Path, monkeypatch) -> dict:
    """Run a tutorial page's blocks in order in ``workdir``; returns the namespace of its python blocks."""
    text = page.read_text()
    blocks = list(FENCE.finditer(text))
    assert blocks, f"{page}: no runnable block"
    monkeypatch.chdir(workdir)
    env = dict(os.environ, PATH=f"{BIN}{os.pathsep}{os.environ['PATH']}")
    namespace: dict = {"__name__": "__tutorial__"}
    for m in blocks:
        line = text[:m.start()].count("\n") + 1
        if m["file"]:
            (workdir / m["file"]).write_text(m["body"])
        elif m["run"] == "bash":
            res = subprocess.run(["bash", "-euo", "pipefail", "-c", m["body"]], cwd=workdir, env=env,
                                 capture_output=True, text=True, timeout=600)
            assert res.returncode == 0, f"{page.name}:{line}: {m['body']!r} failed:\n{res.stdout[-2000:]}{res.stderr[-3000:]}"
        else:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # MDAnalysis: guessed masses, no dt (the reader's own notices)
                exec(compile(m["body"], f"{page.name}:{line}", "exec"), namespace)
    return namespace


def test_tutorials_are_tested():
    pages = sorted(p.name for p in (DOCS / "tutorials").glob("*.md"))
    tested = {"first-run.md", "campaign.md", "foreign-dump.md"}
    assert set(pages) == tested, f"a tutorial without its test here: {sorted(set(pages) - tested)}"


@pytest.mark.lammps
def test_tutorial_first_run(tmp_path, monkeypatch, capsys):
    ns = run_page(DOCS / "tutorials" / "first-run.md", tmp_path, monkeypatch)
    out = capsys.readouterr().out
    u, a, cli = ns["u"], ns["a"], ns["cli"]
    assert len(u.atoms) == 30
    assert len(u.trajectory) == 5  # frames at 0, 0.5, 1, 1.5, 2 ms (dump_interval_s 0.0005)
    assert a.results.time_s[-1] == pytest.approx(0.002, rel=1e-3)
    assert 0 <= a.final["deposit_count"] <= 30 and a.final["state"] == "stable"
    assert cli["final"]["deposit_count"] == a.final["deposit_count"] and cli["final"]["state"] == "stable"
    assert "the command line agrees: True" in out


def test_tutorial_foreign_dump(tmp_path, monkeypatch, capsys):
    ns = run_page(DOCS / "tutorials" / "foreign-dump.md", tmp_path, monkeypatch)
    a = ns["a"]
    import json

    cli = json.loads((tmp_path / "lattice.json").read_text())["final"]
    # the page's numbers: a hexagonal lattice with 5 % gaps, every particle in the deposit
    hexagonal = 3.141592653589793 / (2 * 3 ** 0.5) / 1.05 ** 2
    for final in (a.final, cli):
        assert final["deposit_count"] == 60
        assert final["packing_density"] == pytest.approx(hexagonal, abs=2e-3)
        assert final["psi6"] == pytest.approx(1.0, abs=1e-6)
        assert final["state"] == "unknown"  # no interaction given: nothing guessed
    assert float(ns["psi6"][0]) == pytest.approx(1.0, abs=1e-6)
    assert "packing 0.823 psi6 1.0" in capsys.readouterr().out


@pytest.mark.lammps
@pytest.mark.slow
def test_tutorial_campaign(tmp_path, monkeypatch, capsys):
    for name in ("Snakefile", "workflow", "config"):
        (tmp_path / name).symlink_to(REPO / name)
    ns = run_page(DOCS / "tutorials" / "campaign.md", tmp_path, monkeypatch)
    states = {p["suspension.mg_mM"]: p["state"] for p in ns["summarise"](ns["rows"], ["suspension.mg_mM"])}
    assert states == {0.02: "stable", 8.0: "coagulated"}
    assert len(ns["rows"]) == 2 and all(r["simulated_time_s"] == pytest.approx(0.002, rel=1e-3) for r in ns["rows"])
    assert (tmp_path / "results/campaigns/mg_sweep/phase_diagram.png").stat().st_size > 10_000
    assert "8.0 mM: coagulated" in capsys.readouterr().out


def _modules() -> set[str]:
    out = set()
    for p in (REPO / "workflow" / "epd").rglob("*.py"):
        parts = list(p.relative_to(REPO / "workflow").with_suffix("").parts)
        if parts[-1] == "__main__":  # an entry point (python -m), not an importable API
            continue
        out.add(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return out


def test_api_reference_covers_every_module():
    documented = set()
    for page in (DOCS / "reference" / "api").glob("*.md"):
        documented |= set(re.findall(r"^\.\. automodule:: ([\w.]+)$", page.read_text(), re.M))
    modules = _modules()
    assert "epd.physics.dlvo" in modules and len(modules) > 80
    assert not modules - documented, f"modules missing from docs/reference/api/: {sorted(modules - documented)}"
    assert not documented - modules, f"docs/reference/api/ names modules that do not exist: {sorted(documented - modules)}"


def test_cli_reference_is_current():
    from epd.cli import cli_reference_markdown

    page = (DOCS / "reference" / "cli.md").read_text()
    assert page == cli_reference_markdown(), ("docs/reference/cli.md is stale; regenerate: .venv/bin/python -c "
                                              "'from epd.cli import cli_reference_markdown as f; print(f(), end=\"\")' "
                                              "> docs/reference/cli.md")
    for command in ("run", "analyze", "plan", "figure snapshot"):
        assert f"## `epd {command}`" in page


def test_cli_reference_does_not_follow_the_terminal(monkeypatch):
    from epd.cli import cli_reference_markdown

    monkeypatch.setenv("COLUMNS", "40")
    assert cli_reference_markdown() == (DOCS / "reference" / "cli.md").read_text()
    assert os.environ["COLUMNS"] == "40"


def _conf():
    spec = importlib.util.spec_from_file_location("epd_docs_conf", DOCS / "conf.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_optional_toctree_entries_take_the_pages_that_exist():
    conf = _conf()
    index = "```{toctree}\nguide/scenes\n?integrity\n?guide/*\n```\n```{toctree}\n?*\n```\n"
    pages = ["index", "guide/scenes", "guide/new", "integrity", "extra", "studies/x"]
    got = conf.expand_optional_entries(index, pages)
    assert got == "```{toctree}\nguide/scenes\nintegrity\nguide/new\n```\n```{toctree}\nextra\n```\n"
    assert conf.expand_optional_entries(index, ["index", "guide/scenes"]) == \
        "```{toctree}\nguide/scenes\n```\n```{toctree}\n```\n"
    # every page of the site is in a toctree of index.md or of the API index
    text = conf.expand_optional_entries((DOCS / "index.md").read_text(), conf._page_names())
    listed = {ln.strip() for ln in text.splitlines()} | {"index"}
    api = {f"reference/api/{p.stem}" for p in (DOCS / "reference" / "api").glob("*.md")} - {"reference/api/index"}
    assert set(conf._page_names()) - listed - api == set()
