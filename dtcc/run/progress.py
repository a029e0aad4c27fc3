"""Progress of a run on the console: a live bar on a terminal, plain lines elsewhere.

A bar redrawn in place is unreadable in a log file or a CI job (it degrades to one
truncated line), so when stderr is not a terminal the reporter prints one plain line per
generation, and one every ``every`` seconds inside a long generation.
"""

from __future__ import annotations

import time
from typing import Any

from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from dtcc.run.loop import Reporter

__all__ = ["ConsoleReporter"]


class ConsoleReporter(Reporter):
    """Generation, the kind's figures, evaluations per second, elapsed time and ETA."""

    def __init__(self, console: Console, every: float = 30.0) -> None:
        self.console = console
        self.live = console.is_terminal and not console.quiet
        self.every = every
        self.progress = Progress(
            TextColumn("[bold]gen {task.fields[gen]}"), BarColumn(),
            TextColumn("{task.fields[summary]}  {task.fields[rate]}"),
            TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
            console=console, transient=False)
        self._task: Any = None
        self._total = self._done = self._per_gen = 1
        self._first = 0
        self._started = self._tick = self._said = time.monotonic()
        self._count = 0

    def note(self, text: str) -> None:
        """Print a one-off line (not in ``--quiet``)."""
        if not self.console.quiet:
            self.console.print(text, highlight=False, soft_wrap=True)

    def start(self, total: int, done: int, per_generation: int) -> None:
        """Open the bar in units of evaluations, so the ETA moves within a generation."""
        self._total, self._done, self._per_gen = total, done, max(per_generation, 1)
        self._first = done
        self._started = self._tick = self._said = time.monotonic()
        if self.live:
            self.progress.start()
            self._task = self.progress.add_task(
                "evolve", total=total * self._per_gen, completed=done * self._per_gen,
                gen=f"{done}/{total - 1}", summary="", rate="—")
        elif not self.console.quiet:
            self.console.print(f"evolve: {total - done} of {total} generations to run, "
                               f"about {self._per_gen} evaluations each", highlight=False)

    def evaluated(self, count: int) -> None:
        """Advance by finished evaluations."""
        self._count += count
        if self.live:
            self.progress.advance(self._task, count)
        elif time.monotonic() - self._said >= self.every and not self.console.quiet:
            self._said = time.monotonic()
            self.console.print(f"  gen {self._done}: {self._count} evaluations so far, "
                               f"{self._elapsed()} elapsed", highlight=False)

    def generation(self, row: dict[str, Any], summary: str) -> None:
        """Show the generation's figures."""
        now = time.monotonic()
        rate = self._count / max(now - self._tick, 1e-9)
        self._tick, self._count, self._said = now, 0, now
        self._done = int(row["generation"]) + 1
        gen = f"{row['generation']}/{self._total - 1}"
        if self.live:
            self.progress.update(self._task, gen=gen, summary=summary, rate=speed(rate))
        elif not self.console.quiet:
            self.console.print(f"gen {gen}  {summary}  {speed(rate)}  elapsed "
                               f"{self._elapsed()}  ETA {self._eta()}", highlight=False,
                               soft_wrap=True)

    def stop(self) -> None:
        """Close the bar."""
        if self.live:
            self.progress.stop()

    def _elapsed(self) -> str:
        return _clock(time.monotonic() - self._started)

    def _eta(self) -> str:
        ran = self._done - self._first
        if ran <= 0:
            return "—"
        per = (time.monotonic() - self._started) / ran
        return _clock(per * (self._total - self._done))


def _clock(seconds: float) -> str:
    whole = int(seconds)
    return f"{whole // 3600}:{whole // 60 % 60:02d}:{whole % 60:02d}"


def speed(rate: float) -> str:
    """Evaluations per second, or seconds per evaluation when one takes over a second.

    A team or pipeline evaluation plays whole episodes: "0.0 eval/s" would say nothing.
    """
    if rate >= 1.0 or rate <= 0.0:
        return f"{rate:.1f} eval/s"
    return f"{1.0 / rate:.3g} s/eval"
