"""Shared plumbing of the benchmarks: options, machine description, CSV and plot output.

Every benchmark is one command ``python benchmarks/bench_<name>.py [--tiny] [--out DIR]``.
It measures ratios side by side in one run, prints its figures, and writes
``DIR/<name>.csv`` and ``DIR/<name>.png`` (DIR defaults to ``benchmarks/results``).
``--tiny`` runs a minute size of the same code path (the test suite does, so the
benchmarks cannot rot; timing is never asserted).
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
RESULTS = HERE / "results"
# EPD_WORKFLOW=<checkout>/workflow measures another version of epd side by side (e.g. before a change)
for p in (os.environ.get("EPD_WORKFLOW", str(REPO / "workflow")), str(REPO / "tests")):
    if p not in sys.path:
        sys.path.insert(0, p)


def parser(doc: str) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=doc.splitlines()[0] if doc else None)
    ap.add_argument("--tiny", action="store_true", help="minute sizes (the test suite runs this)")
    ap.add_argument("--out", type=Path, default=RESULTS, help="folder for the CSV and the plot")
    return ap


def machine() -> str:
    """One line: CPU model, logical cores, Python, load average (the figures' context)."""
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    return f"{cpu}, {os.cpu_count()} logical cores, Python {platform.python_version()}, load avg {load}"


def git_commit() -> str:
    try:
        return subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "?"


def write_csv(out: Path, name: str, rows: list[dict]) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}.csv"
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with path.open("w", newline="") as fh:
        fh.write(f"# {machine()}; commit {git_commit()}\n")
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    return path


def read_csv(path: Path) -> list[dict]:
    with Path(path).open(newline="") as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def figure(out: Path, name: str):
    """A matplotlib figure and the path it is saved to (Agg backend, no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    return fig, ax, out / f"{name}.png"


def save(fig, path: Path) -> None:
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def table(rows: list[dict], cols: list[str]) -> str:
    """Fixed-width text table of ``rows`` (floats in 4 significant digits)."""
    def fmt(v):
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    width = {c: max(len(c), *(len(fmt(r.get(c, ""))) for r in rows)) for c in cols}
    lines = ["  ".join(c.rjust(width[c]) for c in cols)]
    lines += ["  ".join(fmt(r.get(c, "")).rjust(width[c]) for c in cols) for r in rows]
    return "\n".join(lines)


def finish(out: Path, name: str, rows: list[dict], cols: list[str], title: str) -> Path:
    """Print the table, write the CSV; returns the CSV path."""
    print(f"== {title}")
    print(f"   machine: {machine()}")
    print(table(rows, cols))
    path = write_csv(out, name, rows)
    print(f"   wrote {path}")
    return path
