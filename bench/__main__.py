"""Run the benchmarks: `python -m bench` runs every self-contained one, one after another;
`python -m bench NAME [ARGS ...]` runs one (`python -m bench --list` names them).

Each benchmark is a module of this folder with a `main()` that reads its own command line and
prints its figure beside its baseline. Those whose docstring says they read a workflow run's
`results/` (NEEDS_RESULTS) and the long ones (LONG) are run only when named.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
NEEDS_RESULTS = {"scale_estimate", "tiller_perturbed"}  # read results/ (sfm, ingest; models) of an earlier run
LONG = {"capture"}  # renders and runs whole captures of 300 and 48 photos: about an hour


def bench_names() -> list[str]:
    """Every benchmark module in this folder, sorted by name."""
    return sorted(m.name for m in pkgutil.iter_modules([str(HERE)]) if not m.name.startswith("_"))


def run(name: str, argv: list[str]) -> int:
    """Import bench.NAME and call its main() with `argv` as its command line; its exit status."""
    module = importlib.import_module(f"bench.{name}")
    sys.argv = [f"bench/{name}.py", *argv]
    status = module.main()
    return status if isinstance(status, int) else 0


def main(argv: list[str]) -> int:
    names = bench_names()
    if argv[:1] == ["--list"]:
        notes = {**{n: "  (needs a workflow run)" for n in NEEDS_RESULTS}, **{n: "  (long: run when named)" for n in LONG}}
        print("\n".join(f"{n}{notes.get(n, '')}" for n in names))
        return 0
    if argv:
        if argv[0] not in names:
            print(f"no benchmark '{argv[0]}'; one of: {', '.join(names)}", file=sys.stderr)
            return 2
        return run(argv[0], argv[1:])
    failed = []
    for name in (n for n in names if n not in NEEDS_RESULTS | LONG):
        print(f"=== bench {name}", flush=True)
        start = time.perf_counter()
        if run(name, []) != 0:
            failed.append(name)
        print(f"=== bench {name}: {time.perf_counter() - start:.0f} s", flush=True)
    if failed:
        print(f"failed: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
