"""The ``servoaxis`` command line: build, run, demo, commission, campaign, report, regression, bench."""
import argparse
import sys
from pathlib import Path


def _build(args):
    from .fmubuild import build_all

    for path in build_all(Path(args.out)):
        print(path)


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


def _demo(args):
    from .reports.demo import run_demo

    run_demo(Path(args.out), fmu_dir=args.fmu_dir)


def _commission(args):
    from .design.commission import main as commission_main

    commission_main(args.rest)


def _campaign(args):
    from .campaigns.campaign import run_campaign_file

    run_campaign_file(args.spec, out=args.out, scheduler=args.scheduler, workers=args.workers,
                      fmu_dir=args.fmu_dir, use_fault_manager=args.fault_manager)


def _report(args):
    from .reports.campaign import write_campaign_report

    print(write_campaign_report(args.results, out=args.out))


def _regression(args):
    from .regression import main as regression_main

    raise SystemExit(regression_main((["--update"] if args.update else [])
                                     + (["--fmu-dir", args.fmu_dir] if args.fmu_dir else [])))


def _bench(args):
    from .bench.run import run_bench

    run_bench(Path(args.out), quick=args.quick)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="servoaxis", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("build", help="build every FMU into build/fmus (or --out)")
    p.add_argument("--out", default="build/fmus")
    p.set_defaults(func=_build)

    p = sub.add_parser("run", help="run one closed-loop scenario from a TOML file")
    p.add_argument("scenario", help="scenario TOML (see scenarios/)")
    p.add_argument("--out", help="result CSV (default out/<name>.csv)")
    p.add_argument("--fault-manager", choices=["fmu", "core", "none"],
                   help="run the FaultManager as FMU (default), as the core called directly, or not at all")
    p.add_argument("--stop-time", type=float)
    p.add_argument("--fmu-dir", help="folder of the FMUs (default build/fmus)")
    p.set_defaults(func=_run)

    p = sub.add_parser("demo", help="the paper's experiment: +2 cm offset on y at t = 10 s; plots and report")
    p.add_argument("--out", default="out/demo")
    p.add_argument("--fmu-dir")
    p.set_defaults(func=_demo)

    p = sub.add_parser("commission", help="fit the parity equations' parameter sets at several temperatures")
    p.add_argument("rest", nargs=argparse.REMAINDER, help="arguments of servoaxis.design.commission")
    p.set_defaults(func=_commission)

    p = sub.add_parser("campaign", help="run a grid or random sample of scenarios (local workers or dask)")
    p.add_argument("spec", help="campaign TOML")
    p.add_argument("--out", help="results file (default out/campaigns/<name>.csv); resumed if present")
    p.add_argument("--scheduler", help="dask.distributed scheduler address, e.g. tcp://HOST:PORT")
    p.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    p.add_argument("--fault-manager", choices=["fmu", "core", "none"],
                   help="override the spec's use_fault_manager (core: the core called directly, faster)")
    p.add_argument("--fmu-dir")
    p.set_defaults(func=_campaign)

    p = sub.add_parser("report", help="HTML report of a campaign results file")
    p.add_argument("results")
    p.add_argument("--out", help="HTML file (default beside the results)")
    p.set_defaults(func=_report)

    p = sub.add_parser("regression", help="re-run the reference scenarios and compare (or --update them)")
    p.add_argument("--update", action="store_true", help="rewrite tests/references/ from this build")
    p.add_argument("--fmu-dir")
    p.set_defaults(func=_regression)

    p = sub.add_parser("bench", help="benchmarks: table on the terminal, out/bench/bench.json")
    p.add_argument("--out", default="out/bench")
    p.add_argument("--quick", action="store_true", help="fewer repetitions")
    p.set_defaults(func=_bench)

    args = parser.parse_args(argv)
    args.func(args)


if __name__ == "__main__":
    sys.exit(main())
