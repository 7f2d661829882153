"""Each benchmark writes what it printed into ``docs/benchmarks.md``, in a section of its own
stamped with the date, the commit and the machine, replacing that section's previous run (the
figures live in the docs, never in the README).

Use: ``with recorded(__file__): main()``. A run that fails writes nothing.
"""

from __future__ import annotations

import contextlib
import datetime
import io
import os
import platform
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "benchmarks.md"
HEADING = "## Benchmark output (written by the benchmarks)"


def machine() -> str:
    """Cores, CPU model and memory of this machine, in words."""
    model = platform.processor() or platform.machine()
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    mem = ""
    with contextlib.suppress(OSError, ValueError, IndexError):
        kb = int(Path("/proc/meminfo").read_text().split("MemTotal:")[1].split()[0])
        mem = f", {kb / 2**20:.0f} GiB"
    return f"{os.cpu_count()} cores ({model}){mem}, Python {platform.python_version()}"


def commit() -> str:
    """The checkout's commit, with ``+changes`` when the working tree differs from it."""
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT, capture_output=True)
    except OSError:
        return "unknown"
    return rev.stdout.strip() + (" +changes" if dirty.stdout.strip() else "") if rev.returncode == 0 else "unknown"


def section(name: str, output: str, when: datetime.datetime | None = None) -> str:
    """The page's section for benchmark ``name``: its stamp and its output."""
    when = when or datetime.datetime.now(datetime.timezone.utc)
    return (
        f"<!-- benchmark: {name} -->\n### `benchmarks/{name}.py`\n\n"
        f"Last run {when:%Y-%m-%d %H:%M} UTC, commit {commit()}, on {machine()}:\n\n"
        f"```text\n{output.rstrip()}\n```\n<!-- end benchmark: {name} -->\n"
    )


def write_section(name: str, output: str, page: Path = PAGE) -> None:
    """Put (or replace) benchmark ``name``'s section on ``page``."""
    text = page.read_text() if page.exists() else "# Measured figures\n"
    block = section(name, output)
    pattern = re.compile(rf"<!-- benchmark: {re.escape(name)} -->.*?<!-- end benchmark: {re.escape(name)} -->\n", re.S)
    if pattern.search(text):
        text = pattern.sub(lambda _: block, text)
    else:
        if HEADING not in text:
            text = text.rstrip() + f"\n\n{HEADING}\n"
        text = text.rstrip() + "\n\n" + block
    tmp = page.with_suffix(".tmp")
    tmp.write_text(text)
    tmp.replace(page)


class _Tee(io.TextIOBase):
    def __init__(self, *streams):
        self.streams = streams

    def write(self, s):
        for st in self.streams:
            st.write(s)
        return len(s)

    def flush(self):
        for st in self.streams:
            st.flush()


@contextlib.contextmanager
def recorded(script: str, page: Path = PAGE):
    """Print as usual and, when the block ends without an error, write what was printed into the
    benchmark's section of ``page``."""
    buffer = io.StringIO()
    with contextlib.redirect_stdout(_Tee(sys.stdout, buffer)):
        yield
    write_section(Path(script).stem, buffer.getvalue(), page)
    print(f"(written into {page.relative_to(ROOT) if page.is_relative_to(ROOT) else page})")
