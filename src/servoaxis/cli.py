"""The ``servoaxis`` command line: one subcommand per tool, each with its real ``--help``.

The subcommand's module is imported only when that subcommand runs (``servoaxis
--help`` and ``servoaxis build`` do not import the simulation and plotting
stack). A command is ``(module, help)``: the module has ``add_arguments(parser)``
and ``run(args)``; the simple commands are defined below in this module.
"""

import argparse
import importlib
import sys
from pathlib import Path

#: name -> (module with add_arguments/run, one-line help); in the order ``servoaxis --help`` lists them
COMMANDS = {
    "build": (__name__ + ":build", "build every FMU into build/fmus (or --out)"),
    "run": (__name__ + ":run", "run one closed-loop scenario from a TOML file"),
    "demo": (__name__ + ":demo", "the paper's experiment: +2 cm offset on y at t = 10 s; plots and report"),
    "campaign": (__name__ + ":campaign", "run a grid or random sample of scenarios (local workers or dask)"),
    "report": (__name__ + ":report", "HTML report of a campaign results file"),
    "regression": (__name__ + ":regression", "re-run the reference scenarios and compare (or --update them)"),
    "bench": (__name__ + ":bench", "benchmarks: table on the terminal, out/bench/bench.json"),
    "results": (
        "servoaxis.reports.results",
        "markdown summary of a committed campaign (variants, envelope, never_harm) against its targets",
    ),
    "record": ("servoaxis.design.record", "run a plant FMU in closed loop and write a recording to commission from"),
    "commission": (
        "servoaxis.design.commission",
        "fit the FaultManager to an axis from recordings of its fault-free operation",
    ),
    "symptom-table": (
        "servoaxis.design.symptom_table",
        "derive the fault-symptom table by fault injection into the plant FMU",
    ),
    "degraded-summary": (
        "servoaxis.campaigns.degraded_summary",
        "the degraded-mode campaign's criteria (issue 14) from its results file",
    ),
    "drift-envelope": (
        "servoaxis.design.drift_envelope",
        "calibrate the soft sensor's uncertainty after the switch on training runs",
    ),
    "controller-design": (
        "servoaxis.design.controller_design",
        "design the PositionController gains on the linearised plant",
    ),
}


class _Simple:
    """A command defined here: ``add_arguments`` and ``run`` as two functions."""

    def __init__(self, add_arguments, run):
        self.add_arguments = add_arguments
        self.run = run


def _build_args(p):
    p.add_argument("--out", default="build/fmus", help="output folder (default build/fmus)")
    p.add_argument(
        "--commissioning",
        help="a commissioning file (servoaxis commission) to pack into "
        "FaultManager.fmu instead of the project's; its geometry becomes the "
        "geometry parameters' start values",
    )


def _build(args):
    from faultmanager.commissioning import CommissioningError

    from .fmubuild import build_all

    try:
        paths = build_all(Path(args.out), args.commissioning)
    except (CommissioningError, FileNotFoundError) as exc:
        raise SystemExit(f"servoaxis build: {exc}") from None
    for path in paths:
        print(path)


def _run_args(p):
    p.add_argument("scenario", help="scenario TOML (see scenarios/)")
    p.add_argument("--out", help="result file: CSV, or Parquet if it ends in .parquet (default out/<name>.csv)")
    p.add_argument(
        "--fault-manager",
        choices=["fmu", "core", "none"],
        help="run the FaultManager as FMU (default), as the core called directly, or not at all",
    )
    p.add_argument("--stop-time", type=float, help="override the scenario's stop time [s]")
    p.add_argument("--fmu-dir", help="folder of the FMUs (default build/fmus)")


def _run(args):
    from .sim.master import Scenario, simulate, write_result
    from .sim.metrics import class_names, format_metrics, run_metrics

    scenario = Scenario.from_toml(args.scenario)
    if args.fault_manager:
        scenario.use_fault_manager = args.fault_manager
    if args.stop_time:
        scenario.stop_time = args.stop_time
    result = simulate(scenario, fmu_dir=args.fmu_dir)
    out = Path(args.out or f"out/{scenario.name}.csv")
    write_result(out, result)
    names = class_names() if scenario.use_fault_manager != "none" else None
    print(f"{scenario.name}:")
    print(format_metrics(run_metrics(result, scenario.plant, names)))
    print(f"result: {out}")


def _demo_args(p):
    p.add_argument(
        "--out",
        default="out/demo",
        help="output folder (default out/demo): paper.parquet (1 kHz), paper_100Hz.csv, figures, report",
    )
    p.add_argument("--fmu-dir", help="folder of the FMUs (default build/fmus)")


def _demo(args):
    from .reports.demo import run_demo

    run_demo(Path(args.out), fmu_dir=args.fmu_dir)


def _campaign_args(p):
    p.add_argument("spec", help="campaign TOML")
    p.add_argument("--out", help="results file (default out/campaigns/<name>.csv); resumed if present")
    p.add_argument("--scheduler", help="dask.distributed scheduler address, e.g. tcp://HOST:PORT")
    p.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    p.add_argument(
        "--fault-manager",
        choices=["fmu", "core", "none"],
        help="override the spec's use_fault_manager (core: the core called directly, faster)",
    )
    p.add_argument("--fmu-dir", help="folder of the FMUs (default build/fmus)")
    p.add_argument(
        "--compare-without",
        action="store_true",
        help="run every run also without a FaultManager (the control error beside: never harm)",
    )


def _campaign(args):
    from .campaigns import run_campaign_file

    run_campaign_file(
        args.spec,
        out=args.out,
        scheduler=args.scheduler,
        workers=args.workers,
        fmu_dir=args.fmu_dir,
        use_fault_manager=args.fault_manager,
        compare_without=args.compare_without,
    )


def _report_args(p):
    p.add_argument("results", help="a campaign's results CSV")
    p.add_argument("--out", help="HTML file (default beside the results)")


def _report(args):
    from .reports.campaign import write_campaign_report

    print(write_campaign_report(args.results, out=args.out))


def _regression_args(p):
    p.add_argument("--update", action="store_true", help="rewrite tests/references/ from this build")
    p.add_argument("--fmu-dir", help="folder of the FMUs (default build/fmus)")


def _regression(args):
    from .regression import main as regression_main

    raise SystemExit(
        regression_main((["--update"] if args.update else []) + (["--fmu-dir", args.fmu_dir] if args.fmu_dir else []))
    )


def _bench_args(p):
    p.add_argument("--out", default="out/bench", help="output folder (default out/bench)")
    p.add_argument("--quick", action="store_true", help="fewer repetitions")


def _bench(args):
    from .bench.run import run_bench

    run_bench(Path(args.out), quick=args.quick)


build = _Simple(_build_args, _build)
run = _Simple(_run_args, _run)
demo = _Simple(_demo_args, _demo)
campaign = _Simple(_campaign_args, _campaign)
report = _Simple(_report_args, _report)
regression = _Simple(_regression_args, _regression)
bench = _Simple(_bench_args, _bench)


def _command(name):
    target = COMMANDS[name][0]
    module, _, attr = target.partition(":")
    mod = importlib.import_module(module)
    return getattr(mod, attr) if attr else mod


def _top_parser():
    parser = argparse.ArgumentParser(
        prog="servoaxis",
        description=__doc__.splitlines()[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="commands:\n"
        + "\n".join(f"  {n:<18} {h}" for n, (_, h) in COMMANDS.items())
        + "\n\n`servoaxis COMMAND --help` tells each command's options.",
    )
    parser.add_argument("command", choices=list(COMMANDS), metavar="COMMAND")
    return parser


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in COMMANDS:
        _top_parser().parse_args(argv[:1] or ["--help"])
        return 2
    name = argv[0]
    cmd = _command(name)
    parser = argparse.ArgumentParser(prog=f"servoaxis {name}", description=COMMANDS[name][1])
    cmd.add_arguments(parser)
    return cmd.run(parser.parse_args(argv[1:]))


if __name__ == "__main__":
    sys.exit(main())
