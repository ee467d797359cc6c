"""The end of a ``signworld batch`` sweep: a summary table per configuration, a cactus plot.

Medians are over the solved runs of a configuration. The ratios compare each configuration with
the baseline on the tasks *both* solved: the median over those tasks of (configuration's planning
time / baseline's), and the same for expansions, so a configuration that solves more tasks is not
charged for the hard tasks only it solved.

Examples
--------
>>> rows = [{"task": "t", "config": "a", "outcome": "solved", "time_planning": 2.0, "time_wall": 2.5,
...          "expansions": 10, "plan_length": 3},
...         {"task": "t", "config": "b", "outcome": "solved", "time_planning": 1.0, "time_wall": 1.5,
...          "expansions": 4, "plan_length": 3}]
>>> [(s.config, s.solved, s.time_ratio) for s in summarize(rows, ["a", "b"], "a")]
[('a', 1, 1.0), ('b', 1, 0.5)]
"""

from __future__ import annotations

import statistics
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rich import box
from rich.table import Table

from engine.batch_run import SOLVED


@dataclass(frozen=True)
class ConfigSummary:
    """One configuration's line of the summary."""

    config: str
    runs: int
    solved: int
    outcomes: Mapping[str, int]
    median_planning: float | None
    median_wall: float | None
    median_expansions: float | None
    median_length: float | None
    time_ratio: float | None
    expansion_ratio: float | None
    common: int


def _median(values: Iterable[Any]) -> float | None:
    numbers = [float(v) for v in values if v is not None]
    return statistics.median(numbers) if numbers else None


def _ratio(rows: Mapping[str, Mapping[str, Any]], base: Mapping[str, Mapping[str, Any]], field: str) -> float | None:
    ratios = []
    for task, row in rows.items():
        other = base.get(task)
        if other is None or row.get(field) is None or other.get(field) is None:
            continue
        if float(other[field]) > 0:
            ratios.append(float(row[field]) / float(other[field]))
    return statistics.median(ratios) if ratios else None


def summarize(rows: Sequence[Mapping[str, Any]], configs: Sequence[str], baseline: str) -> list[ConfigSummary]:
    """One :class:`ConfigSummary` per configuration, in ``configs`` order."""
    solved_by: dict[str, dict[str, Mapping[str, Any]]] = {name: {} for name in configs}
    for row in rows:
        if row["outcome"] == SOLVED and row["config"] in solved_by:
            solved_by[row["config"]][row["task"]] = row
    base = solved_by.get(baseline, {})
    summaries = []
    for name in configs:
        mine = [row for row in rows if row["config"] == name]
        solved = solved_by[name]
        outcomes: dict[str, int] = {}
        for row in mine:
            outcomes[row["outcome"]] = outcomes.get(row["outcome"], 0) + 1
        summaries.append(
            ConfigSummary(
                name,
                len(mine),
                len(solved),
                outcomes,
                _median(r.get("time_planning") for r in solved.values()),
                _median(r.get("time_wall") for r in solved.values()),
                _median(r.get("expansions") for r in solved.values()),
                _median(r.get("plan_length") for r in solved.values()),
                _ratio(solved, base, "time_planning"),
                _ratio(solved, base, "expansions"),
                sum(1 for task in solved if task in base),
            )
        )
    return summaries


def _cell(value: float | None, digits: int = 3, suffix: str = "") -> str:
    return "-" if value is None else f"{value:.{digits}g}{suffix}"


def _ratio_cell(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}×"


def summary_table(summaries: Sequence[ConfigSummary], baseline: str) -> Table:
    """The rich table printed at the end of a sweep (the baseline marked with ``*``)."""
    table = Table(
        title="signworld batch",
        box=box.SIMPLE_HEAD,
        pad_edge=False,
        collapse_padding=True,
        caption_justify="left",
        caption=(
            f"* baseline: {baseline}. plan s, expanded, length: medians over solved runs. time ×, exp. ×: "
            "median ratio to the baseline over the tasks both solved."
        ),
    )
    headers = (
        "configuration",
        "solved",
        "no plan",
        "failed",
        "timeout",
        "memout",
        "plan s",
        "expanded",
        "length",
        "time ×",
        "exp. ×",
    )
    for header in headers:
        table.add_column(header, justify="left" if header == "configuration" else "right", no_wrap=True)
    for s in summaries:
        failed = sum(s.outcomes.get(name, 0) for name in ("error", "invalid", "crash"))
        table.add_row(
            s.config + (" *" if s.config == baseline else ""),
            f"{s.solved}/{s.runs}",
            str(s.outcomes.get("unsolved", 0)),
            str(failed),
            str(s.outcomes.get("timeout", 0)),
            str(s.outcomes.get("memout", 0)),
            _cell(s.median_planning),
            _cell(s.median_expansions, 6),
            _cell(s.median_length, 4),
            _ratio_cell(s.time_ratio),
            _ratio_cell(s.expansion_ratio),
        )
    return table


def cactus_plot(rows: Sequence[Mapping[str, Any]], configs: Sequence[str], out: Path) -> None:
    """Draw solved runs against planning time, one line per configuration, into ``out`` (PNG).

    matplotlib is imported here only: a sweep that draws nothing does not pay for it.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    try:
        positive = []
        for name in configs:
            times = sorted(
                float(row["time_planning"])
                for row in rows
                if row["config"] == name and row["outcome"] == SOLVED and row.get("time_planning") is not None
            )
            positive += [t for t in times if t > 0]
            axes.step(times, range(1, len(times) + 1), where="post", label=f"{name} ({len(times)})")
        if positive:
            axes.set_xscale("log")
        tasks = len({row["task"] for row in rows})
        axes.set_ylim(bottom=0)
        axes.set_xlabel("planning time per task (s)")
        axes.set_ylabel("tasks solved")
        axes.set_title(f"solved within a time, {tasks} tasks")
        axes.grid(True, which="both", alpha=0.3)
        axes.legend(loc="lower right")
        figure.tight_layout()
        figure.savefig(out, metadata={"Software": None})
    finally:
        plt.close(figure)


__all__ = ["ConfigSummary", "cactus_plot", "summarize", "summary_table"]
