# SPDX-License-Identifier: Apache-2.0
"""`irnuc batch` (python3 -m irnuc.batch): correct many sequences on Dask, see irnuc.dask.

    python3 -m irnuc.batch IN... -o DIR [--scheduler ADDRESS | --workers N] [--format .npy]
                           [--retries 3] [--table CSV] [--task-timeout S] [-- CORRECT_FLAGS...]

Everything after "--" is passed to each sequence's ``irnuc correct`` run unchanged (--method,
method parameters, raw hints, --out-dtype ...). The C++ ``irnuc batch`` command parses and checks
the same flags and runs this module. A sequence whose workers die, or that runs longer than
--task-timeout, fails alone; the summary at the end lists every failure with its reason. Exit
status: 0 when every sequence is done or skipped, 1 for bad usage or parameters, 2 when a sequence
failed (the others are still corrected).
"""

import argparse
import sys


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    correct_flags = []
    if "--" in argv:
        i = argv.index("--")
        argv, correct_flags = argv[:i], argv[i + 1:]
    ap = argparse.ArgumentParser(prog="irnuc batch", description=__doc__.splitlines()[0])
    ap.add_argument("inputs", nargs="+", metavar="IN")
    ap.add_argument("-o", "--output", required=True, metavar="DIR")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--scheduler", metavar="ADDRESS", help="tcp://HOST:8786 of a running scheduler")
    g.add_argument("--workers", type=int, metavar="N", help="local cluster of N worker processes")
    ap.add_argument("--format", default=".npy", help="output extension (default .npy)")
    ap.add_argument("--retries", type=int, default=3)
    ap.add_argument("--table", help="summary CSV (default DIR/batch.csv)")
    ap.add_argument("--task-timeout", type=float, default=0, metavar="S",
                    help="seconds one try of a sequence may take before its worker is killed "
                         "and the sequence fails (default 0: no limit)")
    a = ap.parse_args(argv)

    import irnuc
    from irnuc import dask as idask

    client = None
    try:
        if a.scheduler:
            from dask.distributed import Client

            client = Client(a.scheduler)
        rows = idask.correct_files(a.inputs, a.output, client=client, format=a.format,
                                   table=a.table, flags=correct_flags, workers=a.workers,
                                   retries=a.retries, task_timeout=a.task_timeout)
    except (irnuc.IoError, irnuc.DataError) as e:
        print(f"irnuc batch: error: {e}", file=sys.stderr)
        return 2
    except ValueError as e:
        print(f"irnuc batch: error: {e}", file=sys.stderr)
        return 1
    except OSError as e:
        print(f"irnuc batch: error: {e}", file=sys.stderr)
        return 2
    finally:
        if client is not None:
            client.close()
    failed = 0
    for r in rows:
        for w in r.get("warnings", []):
            print(f"irnuc batch: warning: {w}", file=sys.stderr)
        if r["status"].startswith("failed"):
            failed += 1
            print(f"irnuc batch: {r['path']}: {r['status']}", file=sys.stderr)
        else:
            mp = r["mpix_per_s"]
            print(f"irnuc batch: {r['status']:7s} {r['path']} -> {r['output']} "
                  f"({r['frames']} frames, {mp:.1f} Mpix/s)", file=sys.stderr)
    done = sum(r["status"] == "done" for r in rows)
    print(f"irnuc batch: {done} corrected, {sum(r['status'] == 'skipped' for r in rows)} "
          f"skipped, {failed} failed", file=sys.stderr)
    return 2 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
