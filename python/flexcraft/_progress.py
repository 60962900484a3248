"""Progress of long work (portraits, sweeps, simulations), reported after every
chunk: a callable ``progress`` gets ``(done, total)``; ``True`` shows tqdm
(terminal or notebook) or, without tqdm, one line on stderr; ``False`` nothing.
A bar appears only for long work: when the caller knows it will take more than
one chunk (``long``), or else from the second chunk on, so short work stays
silent."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any


class Progress:
    """Report ``done`` of ``total`` units (``unit``, e.g. "points" or "s") of ``desc``.

    ``long`` True/False: whether the work spans several chunks (known up front);
    None: judged by the work itself, a bar from the second report on.
    """

    def __init__(self, progress: Any, total: float, *, desc: str, unit: str, long: bool | None = None) -> None:
        self.total, self.desc, self.unit, self.long = total, desc, unit, long
        self.callback: Callable[[Any, Any], Any] | None = progress if callable(progress) else None
        self.show = bool(progress) and self.callback is None and long is not False
        self.reports, self.done = 0, 0
        self.bar: Any = None
        self.line = False

    def advance(self, n: float) -> None:
        """Report ``n`` more units done."""
        self.update(self.done + n)

    def update(self, done: float) -> None:
        """Report ``done`` units of ``total`` done."""
        self.reports += 1
        if self.callback is not None:
            self.callback(done, self.total)
        elif self.show and (self.long or (self.reports >= 2 and done < self.total)):
            if self.bar is None and not self.line:
                try:
                    from tqdm.auto import tqdm

                    self.bar = tqdm(total=self.total, initial=self.done, unit=self.unit, desc=self.desc)
                except ImportError:
                    self.line = True
            if self.bar is not None:
                self.bar.update(done - self.done)
            else:
                print(f"\r{self.desc}: {_amount(done)}/{_amount(self.total)} {self.unit} "
                      f"({100 * done / self.total:.0f} %)", end="", file=sys.stderr, flush=True)
        self.done = done

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.line:
            print(file=sys.stderr, flush=True)


def _amount(x: float) -> str:
    """Counts with thousands separators, times to six digits."""
    return f"{int(x):,}" if float(x).is_integer() else f"{x:,.6g}"
