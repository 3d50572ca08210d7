"""Where our phase boundaries lie: between the grid points where the (majority) state changes.

A boundary is declared in the report config as the paper states it: a paper number (the axis value),
the classes below it and the classes above it, on the point's ``state`` or its ``t_c_class``
(epd.campaign.table.summarise gives both per point, from the replicas). Along the axis, in each row
of the other axes, ours is the bracket [x_i, x_i+1] of the first neighbours with x_i in a class
below and x_i+1 in a class above. The paper's value is "within one grid step" when it lies in the
bracket widened by one grid step on each side.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Bracket:
    """One row of the boundary table: the other axes' values, our bracket (point ids) and the verdict."""

    row: dict            # values of the other axes in this row
    lo: str | None       # point id of x_i (None: no change found)
    hi: str | None       # point id of x_i+1
    verdict: str         # "yes", "no", "beyond the grid"
    detail: str          # what the grid shows (words, no numbers)


def find_brackets(points: list[dict], axis: str, paper_value: float, on: str, below, above) -> list[Bracket]:
    """``points``: per point its ``point`` id, axis values and ``state``/``t_c_class`` (summarise rows)."""
    others = [k for k in points[0] if k not in (axis, "point", "replicas", "state", "state_agreement", "t_c_s",
                                                "t_c_class", "label")] if points else []
    rows: dict[tuple, list[dict]] = {}
    for p in points:
        rows.setdefault(tuple(p.get(k) for k in others), []).append(p)
    out = []
    for key, ps in sorted(rows.items(), key=lambda kv: [str(v) for v in kv[0]]):
        ps = sorted(ps, key=lambda p: p[axis])
        xs = [p[axis] for p in ps]
        cls = [p[on] for p in ps]
        row = dict(zip(others, key, strict=True))
        hit = next((i for i in range(len(ps) - 1) if cls[i] in below and cls[i + 1] in above), None)
        if hit is not None:
            lo_x = xs[max(hit - 1, 0)]
            hi_x = xs[min(hit + 2, len(xs) - 1)]
            ok = lo_x <= paper_value <= hi_x
            out.append(Bracket(row, ps[hit]["point"], ps[hit + 1]["point"], "yes" if ok else "no",
                               "the class changes between these neighbours"))
            continue
        if all(c in below for c in cls):
            verdict = "beyond the grid" if paper_value >= xs[-1] else "no"
            out.append(Bracket(row, None, None, verdict, "every point is in a class below the boundary"))
        elif all(c in above for c in cls):
            verdict = "beyond the grid" if paper_value <= xs[0] else "no"
            out.append(Bracket(row, None, None, verdict, "every point is in a class above the boundary"))
        else:
            out.append(Bracket(row, None, None, "no", "no neighbours go from a class below to a class above"))
    return out
