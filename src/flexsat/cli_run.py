"""The verbs that write a results file: `run` (with its progress display, its exit codes for a
failed solve and a full disk) and `recover` (docs/cli.md, docs/reliability.md)."""

import errno
import sys
import time
from pathlib import Path

from .mesh import build_mesh
from .modal import mode_table
from .model import ModelError, load_model


class _Progress:
    """A rich progress bar on a terminal, plain lines otherwise, nothing with --quiet."""

    def __init__(self, quiet, verbose):
        self.quiet, self.verbose = quiet, verbose
        self.bar = None
        self.start = time.perf_counter()
        if not quiet and sys.stderr.isatty():
            from rich.progress import (BarColumn, Progress, TextColumn, TimeElapsedColumn,
                                       TimeRemainingColumn)
            self.bar = Progress(TextColumn("{task.description}"), BarColumn(),
                                TextColumn("{task.completed}/{task.total}"),
                                TextColumn("{task.fields[info]}"), TimeElapsedColumn(),
                                TimeRemainingColumn(), transient=False)
            self.bar.start()
            self.task = None

    def __call__(self, k, n, t, res):
        if self.quiet:
            return
        info = f"t={t:.6g} it={res.iterations} |P|={res.residual:.2e}"
        if self.verbose and res.history:
            info += "  history " + " ".join(f"{h:.2e}" for h in res.history)
        if self.bar is not None:
            if self.task is None:
                self.task = self.bar.add_task("solving", total=n, info="")
            self.bar.update(self.task, completed=k, info=info)
            if self.verbose:
                self.bar.console.print(f"step {k}/{n} {info}")
        elif self.verbose or k == n or k % max(1, n // 100) == 0:
            print(f"step {k}/{n} {info}", file=sys.stderr, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.stop()


def _refuse_the_model_as_output(model, out):
    """The results file must not be the model file (``-o MODEL``, or a model named *.h5 and its
    default output): writing it would destroy the model."""
    same = out.resolve() == Path(model).resolve()
    if not same and out.exists():
        try:
            same = out.samefile(model)
        except OSError:
            pass
    if same:
        raise ModelError("-o", f"the results file {out} is the model file itself: name another "
                         "results file with -o")


def cmd_run(args):
    from .results import LockedError, ResumeError
    from .simulation import SolverError, is_complete, simulate

    model = load_model(args.model)
    build_mesh(model)  # geometry errors are input errors: report them before any output
    out = Path(args.output) if args.output else Path(args.model).with_suffix(".h5")
    _refuse_the_model_as_output(args.model, out)
    if args.resume and not out.exists():
        raise ModelError("--resume", f"no results file {out} to resume")
    if out.exists() and not (args.resume or args.force):
        raise ModelError("-o", f"the results file {out} exists: --force overwrites it, "
                               "--resume continues it")
    if args.resume and is_complete(out, model):
        print(f"results: {out} is complete")
        return 0
    progress = _Progress(args.quiet, args.verbose)
    try:
        sim = simulate(model, output=out, progress=progress, resume=args.resume)
    except LockedError as exc:
        raise ModelError("-o", f"{exc}: wait for it, or write to another file") from None
    except ResumeError as exc:
        raise ModelError("--resume", f"{out}: {exc}") from None
    except SolverError as exc:
        print(f"error: {args.model}: {exc.describe()}\n(results up to the last converged step "
              f"are in {out}, status 'failed')", file=sys.stderr)
        return 1
    except OSError as exc:
        if exc.errno not in _WRITE_FAILURES:
            raise ModelError("-o", f"cannot write the results file {out}: {exc}") from None
        advice = ("every step written before is kept: free space and continue with --resume"
                  if out.exists() else "nothing was written: free space and run it again")
        print(f"error: {out}: {exc.strerror or exc}; {advice}", file=sys.stderr)
        return 1
    finally:
        progress.close()
    if not args.quiet:
        if sim.modes is not None:
            print("\n".join(mode_table(sim.modes)))
        print(f"results: {out} ({time.perf_counter() - progress.start:.2f} s)")
    return 0


# errors of a run's results that are not the user's input: the disk, a quota, the file system
_WRITE_FAILURES = {errno.ENOSPC, errno.EFBIG, errno.EDQUOT, errno.EIO}


def cmd_recover(args):
    from .results import LockedError, WriterLock, recover

    path = Path(args.results)
    if not path.is_file():
        raise ModelError(None, "no such results file", file=str(path))
    try:
        with WriterLock(path):
            steps, why = recover(path)
    except LockedError as exc:
        raise ModelError(None, f"{exc}: it cannot be recovered while it is written",
                         file=str(path)) from None
    except OSError as exc:
        raise ModelError(None, f"cannot recover it: {exc}", file=str(path)) from None
    print(f"{path}: {steps} steps kept" + (f"; the rest dropped: {why}" if why else ""))
    return 0
