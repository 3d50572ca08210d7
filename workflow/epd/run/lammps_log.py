"""LAMMPS's own timer in log.lammps: the loop time, the per-section split and the per-rank spread.

After every ``run`` LAMMPS prints the loop time, a table ``MPI task timing breakdown`` (per section:
min, avg and max over the ranks, seconds) and the per-rank histograms of local atoms, ghosts and
neighbours (ave, max, min). :func:`run_timings` reads them, one :class:`RunTiming` per ``run``;
:func:`balance_summary` sums the runs of a log into the spread a user (and the Slurm test) reads:
how evenly the ranks shared the pair work and the particles.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

SECTIONS = ("Pair", "Bond", "Kspace", "Neigh", "Comm", "Output", "Modify", "Other")
_LOOP = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", re.M)
_NUM = r"([-+0-9.eE]+|nan|inf)"
_ROW = re.compile(rf"^(\w+)\s*\|\s*{_NUM}?\s*\|\s*{_NUM}\s*\|\s*{_NUM}?\s*\|", re.M)
_CPU = re.compile(r"^(\S+)% CPU use with (\d+) MPI tasks x (\d+) OpenMP threads", re.M)
_HIST = re.compile(rf"^(Nlocal|Nghost|Neighs):\s+{_NUM} ave\s+{_NUM} max\s+{_NUM} min", re.M)


@dataclass(frozen=True)
class RunTiming:
    """One ``run`` of a log: loop time (s), procs (LAMMPS's figure: MPI tasks x OpenMP threads), steps, atoms;
    ``mpi_tasks`` (None when LAMMPS printed no timer table: a ``post no`` run); ``sections`` name -> (min, avg, max) s over ranks
    (min = max = avg for ``Other``, which LAMMPS gives as an average only); ``per_rank`` Nlocal / Nghost / Neighs
    -> (ave, max, min) over ranks; ``cpu_pct`` the CPU time of the loop over its wall time (rank 0, percent)."""

    loop_s: float
    procs: int
    steps: int
    atoms: int
    sections: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    per_rank: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    cpu_pct: float | None = None
    mpi_tasks: int | None = None


def run_timings(text: str) -> list[RunTiming]:
    """Every run's timer of a log.lammps text, in order (runs of 0 steps included)."""
    out = []
    marks = list(_LOOP.finditer(text))
    for i, m in enumerate(marks):
        block = text[m.end(): marks[i + 1].start() if i + 1 < len(marks) else len(text)]
        sections = {}
        table = block.split("MPI task timing breakdown", 1)
        if len(table) == 2:
            for row in _ROW.finditer(table[1].split("\n\n", 1)[0]):
                name, lo, avg, hi = row.groups()
                if name in SECTIONS:
                    a = float(avg)
                    sections[name] = (float(lo) if lo else a, a, float(hi) if hi else a)
        per_rank = {h.group(1): (float(h.group(2)), float(h.group(3)), float(h.group(4)))
                    for h in _HIST.finditer(block)}
        cpu = _CPU.search(block)
        out.append(RunTiming(float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4)), sections,
                             per_rank, float(cpu.group(1)) if cpu else None, int(cpu.group(2)) if cpu else None))
    return out


def log_timings(path: Path) -> list[RunTiming]:
    return run_timings(Path(path).read_text(errors="replace"))


def balance_summary(runs: list[RunTiming]) -> dict:
    """Sums over the runs with a timer table: loop time, steps, per section (min, avg, max) s, the balance ratios.

    LAMMPS prints the table only for a ``run ... post yes``: the run driver's last chunk of each segment.

    ``pair_min_over_max``: the least busy rank's pair time over the busiest one's (1 = even, 0 = one rank
    idle); ``nlocal_min_over_max``: the same for the local particles of the last run; ``cpu_pct``: the last
    run's CPU time over its wall time on rank 0 (below 100 when the rank had to share its core).
    """
    runs = [r for r in runs if r.steps > 0 and r.sections]
    if not runs:
        return {}
    sec: dict[str, list[float]] = {}
    for r in runs:
        for name, v in r.sections.items():
            acc = sec.setdefault(name, [0.0, 0.0, 0.0])
            for k in range(3):
                acc[k] += v[k]
    out: dict = {"runs": len(runs), "mpi_tasks": runs[-1].mpi_tasks, "cpu_pct": runs[-1].cpu_pct, "steps": sum(r.steps for r in runs),
                 "loop_s": sum(r.loop_s for r in runs), "sections": {k: tuple(v) for k, v in sec.items()}}
    pair = sec.get("Pair")
    out["pair_min_over_max"] = pair[0] / pair[2] if pair and pair[2] > 0 else None
    nl = runs[-1].per_rank.get("Nlocal")
    out["nlocal_min_over_max"] = nl[2] / nl[1] if nl and nl[1] > 0 else None
    return out
