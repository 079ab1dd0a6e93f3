"""The ``sts`` command: one subcommand per pipeline stage.

Each stage lives in its own module ``sts_pipeline.stages.<stage>`` that provides
``add_arguments(parser)`` and ``run(args)``. Modules are imported only when
their subcommand runs, so ``sts --help`` stays fast.

Exit codes: 0 success, 2 bad input, a disk that refuses a write (full, read-only,
permission denied: one line on stderr naming the file and the problem) or a job limit
(``--max-wall-s``, ``--max-memory-gb``), 1 internal error; 130 interrupted (Ctrl-C, the
workflow gone), 143 terminated (SIGTERM), 128 + N a limited stage's process killed by
signal N; ``sts check`` returns 3 when outputs need rebuilding. The long stages run in a
child process under their limits (``guards.run_limited``).
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import importlib
import logging
import os
import sys
import threading
import traceback
from collections.abc import Callable
from typing import NoReturn

from sts_pipeline import __version__, guards
from sts_pipeline.errors import InputError, is_write_fault
from sts_pipeline.stages.options import check_outputs, check_ranges

# (subcommand, module, one-line help); order is the order of the pipeline.
STAGES: list[tuple[str, str, str]] = [
    ("init", "sts_pipeline.stages.init", "write a workflow config for a folder of recordings"),
    ("synth", "sts_pipeline.stages.synth", "generate the demo cohort (PiG c3d + ground truth)"),
    ("compile", "sts_pipeline.stages.compile", "compile the numba kernels into numba's cache"),
    ("truth", "sts_pipeline.stages.truth", "copy a synthetic subject's truth into the results"),
    (
        "ingest",
        "sts_pipeline.stages.ingest",
        "read one c3d/trc recording into markers, forces, meta",
    ),
    (
        "sagittal",
        "sts_pipeline.stages.sagittal",
        "sagittal joint centres, link angles, rise detection",
    ),
    ("model", "sts_pipeline.stages.model", "per-subject segment lengths and Winter model"),
    (
        "anthropometry",
        "sts_pipeline.stages.anthropometry",
        "print Winter anthropometry for given lengths",
    ),
    ("contact", "sts_pipeline.stages.contact", "chair-contact Gaussian and Kelvin-Voigt fits"),
    (
        "invdyn",
        "sts_pipeline.stages.invdyn",
        "inverse dynamics with measured and modelled chair force",
    ),
    (
        "simulate",
        "sts_pipeline.stages.simulate",
        "OSC forward simulation (analytic or QP controller)",
    ),
    ("whatif", "sts_pipeline.stages.whatif", "knee-strength what-if sweep (one QP run each)"),
    ("baseline", "sts_pipeline.stages.baseline", "Bezier dynamic-optimisation baseline"),
    ("template", "sts_pipeline.stages.template", "the cohort's rise template (Bezier, durations)"),
    ("predict", "sts_pipeline.stages.predict", "predict a subject's rise in a scenario"),
    (
        "validate-prediction",
        "sts_pipeline.stages.validate_prediction",
        "leave-one-subject-out validation of the prediction",
    ),
    (
        "export-opensim",
        "sts_pipeline.stages.export_opensim",
        "OpenSim .osim/.mot/ExternalLoads/.sto export and inverse-dynamics check",
    ),
    ("moco", "sts_pipeline.stages.moco", "OpenSim MocoTrack of the rise (a peer method)"),
    ("report", "sts_pipeline.stages.report", "comparison report (HTML, figures, summary.csv)"),
    ("check", "sts_pipeline.stages.check", "list missing/unreadable/stale workflow outputs"),
    (
        "docs-tables",
        "sts_pipeline.stages.docs_tables",
        "rewrite or check the docs' generated tables from a results tree",
    ),
]

log = logging.getLogger("sts_pipeline")

# Every stage logs while its imports (numpy, scipy, numba: seconds, tens under load) run past
# IMPORT_NOTICE_S, then every progress.EVERY_S, so that no job is silent for more than 15 s
# (issue 30, benchmarks/log_silence.py); a quick start and bad input stay silent / one line.
ANNOUNCED_STAGES = tuple(name for name, _, _ in STAGES)
#: seconds of importing before the first such line
IMPORT_NOTICE_S = 5.0
LOG_FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"


def _build_parser(argv: list[str]) -> tuple[argparse.ArgumentParser, dict[str, object]]:
    parser = argparse.ArgumentParser(
        prog="sts",
        description="Sit-to-stand pipeline: raw c3d -> four-link model -> OSC simulation.",
        epilog="Run 'sts <stage> --help' for a stage's inputs, outputs and options.",
    )
    parser.add_argument("--version", action="version", version=f"sts-pipeline {__version__}")
    parser.add_argument("-q", "--quiet", action="store_true", help="only warnings and errors")
    sub = parser.add_subparsers(dest="stage", metavar="<stage>", title="stages")
    modules: dict[str, object] = {}
    wanted = next((a for a in argv if not a.startswith("-")), None)
    for name, module_name, help_text in STAGES:
        sp = sub.add_parser(name, help=help_text, description=help_text)
        if name == wanted:
            module = importlib.import_module(module_name)
            sp.description = (module.__doc__ or help_text).strip()
            sp.formatter_class = argparse.RawDescriptionHelpFormatter
            module.add_arguments(sp)
            if name in guards.GUARDED_STAGES:
                guards.add_limit_arguments(sp)
            modules[name] = module
            parser.stage_parser = sp  # its declared options' ranges (cli.main)
    return parser, modules


def _announced(argv: list[str]) -> str | None:
    """The stage of ``argv`` if it is announced before its imports (``ANNOUNCED_STAGES``;
    not with -q, --help or --version), else None."""
    stage = next((a for a in argv if not a.startswith("-")), None)
    if stage not in ANNOUNCED_STAGES:
        return None
    quiet = {"-q", "--quiet"} & set(argv[: argv.index(stage)])
    if quiet or {"-h", "--help", "--version"} & set(argv):
        return None
    return stage


def main(argv: list[str] | None = None) -> int:
    """``sts``: run the stage ``argv`` names and return its exit code. Called without
    ``argv`` (the ``sts`` script, ``python -m sts_pipeline.cli``: the process's entry) it
    ends the process itself when the stage returns (:func:`end_process`)."""
    if argv is None:
        end_process(_main(sys.argv[1:]))
    return _main(argv)


def end_process(code: int) -> NoReturn:
    """End this process with ``code`` as the interpreter's exit would, less its teardown of
    every module object (~0.1 s with numpy, pandas and numba loaded, a tenth of a warm
    analytic simulate job; issue 30, docs/results.md): the other non-daemon threads are
    joined, the ``atexit`` handlers run (logging's flush, tempfile's and multiprocessing's
    clean-ups), stdout and stderr are flushed, then ``os._exit``. The stages' files are
    complete before this (``io.files`` commits them, closed and synced)."""
    for thread in threading.enumerate():
        if thread is not threading.current_thread() and not thread.daemon:
            thread.join()
    atexit._run_exitfuncs()  # what the interpreter runs at exit, before its teardown
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(code)


def _main(argv: list[str]) -> int:
    argv = list(argv)
    announced = _announced(argv)
    if announced is None:
        parser, modules = _build_parser(argv)
    else:  # a line while the stage's imports (numpy, scipy, numba) take seconds under load;
        # none when they are quick, so that bad input stays one line
        from sts_pipeline.progress import heartbeat

        logging.basicConfig(level=logging.INFO, format=LOG_FORMAT, datefmt="%H:%M:%S")
        what = f"sts {announced} (pid {os.getpid()}): importing its modules"
        with heartbeat(log, what, first_s=IMPORT_NOTICE_S):
            parser, modules = _build_parser(argv)
    args = parser.parse_args(argv)
    if args.stage is None:
        parser.print_help()
        return 0
    logging.basicConfig(
        level=logging.WARNING if args.quiet else logging.INFO,
        format=LOG_FORMAT,
        datefmt="%H:%M:%S",
    )
    # stop when the workflow that started us is gone; the long stages under their limits
    stops: list[object] = []
    module = modules[args.stage]

    def start() -> object:
        stops.append(guards.watch_workflow(args.stage))  # gone already: WorkflowGone, 130
        # every numeric option against its range (stages/options.py, the declared fields')
        check_ranges(args.stage, args, getattr(parser, "stage_parser", None))
        check_outputs(args.stage, args)  # no output location that cannot be written
        if args.stage not in guards.GUARDED_STAGES:
            return module.run(args)  # a workflow tool may return its exit code
        # wall-clock and memory limits: the stage runs in a child this process supervises
        return guards.run_limited(
            args.stage,
            lambda: _outcome(args.stage, lambda: module.run(args)),
            wall_s=args.max_wall_s,
            memory_gb=args.max_memory_gb,
        )

    try:
        return _outcome(args.stage, start)
    finally:
        for stop in stops:  # the job is over: its guards end with it
            if stop is not None:
                stop.set()


def _outcome(stage: str, job: Callable[[], object]) -> int:
    """Run ``job`` and return its exit code (module docstring): bad input and a refusing disk
    are one line and 2, an interruption 130, a bug the traceback and 1."""
    try:
        code = job()
    except InputError as exc:
        message = " ".join(str(exc).split())  # one line even if a library's text is not
        print(f"sts {stage}: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        if not guards.stopped.is_set():  # else the watch said why, in one line
            print(f"sts {stage}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        if is_write_fault(exc):  # a full or read-only disk outside io.files: not a bug
            print(f"sts {stage}: error: {_fault_line(exc)}", file=sys.stderr)
            return 2
        traceback.print_exc()  # an internal error: keep the traceback for the log
        print(f"sts {stage}: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    return code if isinstance(code, int) and not isinstance(code, bool) else 0


def _fault_line(exc: OSError) -> str:
    """``<path>: <system reason>`` of a write fault (both paths of a rename)."""
    reason = os.strerror(exc.errno)
    paths = [str(p) for p in (exc.filename, exc.filename2) if p is not None]
    if not paths:
        return f"a file could not be written ({reason}; the system named no file)"
    return f"{' -> '.join(paths)}: {reason}"


if __name__ == "__main__":
    sys.exit(main())
