"""``warptribo sweep SWEEP.toml``: run a parameter sweep on a local or a remote Dask cluster."""

HELP = ("run a parameter sweep (many scene runs) on a local Dask cluster or a running scheduler: "
        "writes DIR/points/<id>/, DIR/table.csv and DIR/plots/")


def add_arguments(p):
    p.add_argument("sweep", nargs="?", help="sweep file (path) or the name of a shipped sweep (see --list)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="submit to a running dask.distributed scheduler (e.g. tcp://10.0.0.5:8786); "
                        "default: start a local cluster on 127.0.0.1")
    p.add_argument("--workers", "-w", type=int, default=None,
                   help="local cluster: number of worker processes (default: the sweep's `workers`, else one per "
                        "CPU core, or one per GPU for device cuda); with --scheduler: wait for this many workers")
    p.add_argument("--out", "-o", default=None, help="sweep folder (default runs/sweep-NAME/)")
    p.add_argument("--device", "-d", default=None,
                   help="cpu, cuda or cuda:N (default: the sweep file's device, else cpu); cuda: one GPU per worker")
    p.add_argument("--gpus", default=None, metavar="LIST",
                   help="local cluster with device cuda: the GPUs to use, e.g. 0,1,3 (default: all visible)")
    p.add_argument("--no-retry-failed", dest="retry_failed", action="store_false",
                   help="keep points that failed before as failed instead of running them again")
    p.add_argument("--no-warmup", dest="warmup", action="store_const", const=False, default=None,
                   help="submit every point at once (default: the first point runs alone to fill the Warp cache)")
    p.add_argument("--warp-cache", default=None, metavar="DIR",
                   help="Warp kernel cache for the workers (default: $WARP_CACHE_PATH, else Warp's per-user cache)")
    p.add_argument("--dashboard", default=None, metavar="HOST:PORT",
                   help="local cluster: serve the Dask dashboard there (e.g. 127.0.0.1:8787; needs bokeh); default off")
    p.add_argument("--dry-run", action="store_true", help="list the points and whether each is done; run nothing")
    p.add_argument("--list", action="store_true", help="list the shipped sweeps and exit")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")


def _list() -> int:
    from ..params import tomllib
    from ..sweep.spec import list_sweeps

    files = list_sweeps()
    width = max((len(p.stem) for p in files), default=10)
    for p in files:
        try:
            desc = tomllib.loads(p.read_text()).get("sweep", {}).get("description", "")
        except Exception:  # noqa: BLE001 - a broken file still shows up in the list
            desc = "(not valid TOML)"
        print(f"{p.stem:<{width}}  {desc}")
    return 0


def _dry_run(spec, out) -> int:
    from ..sweep.runner import default_sweep_dir, point_state, read_record

    out = out or default_sweep_dir(spec.name)
    points = spec.points()
    print(f"sweep {spec.name}: scene {spec.scene}, preset {spec.preset}, device {spec.device}, "
          f"{spec.mode}, {len(points)} points -> {out}")
    for p in points:
        state = point_state(read_record(out, p), p, spec)
        inputs = ", ".join(f"{k}={v!r}" for k, v in p.inputs.items())
        print(f"  {p.index:4d}  {p.point_id}  {state:<10s}  {inputs}")
    return 0


def main(args) -> int:
    from ..errors import InputError

    if args.list:
        return _list()
    if not args.sweep:
        raise InputError("sweep: give a sweep file or the name of a shipped sweep (see `warptribo sweep --list`)")
    from ..sweep.spec import load_sweep

    spec = load_sweep(args.sweep)
    if args.dry_run:
        return _dry_run(spec, args.out)
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers: expected an integer >= 1, got {args.workers}")
    try:
        import distributed  # noqa: F401
    except ImportError as exc:
        raise InputError("sweep: needs dask.distributed; install it with  pip install 'warptribo[sweep]'  "
                         "(or  pip install 'dask[distributed]')") from exc
    from ..sweep.runner import run_sweep

    gpus = [g for g in args.gpus.split(",") if g.strip()] if args.gpus else None
    try:
        res = run_sweep(spec, args.out, scheduler=args.scheduler, workers=args.workers, device=args.device,
                        gpus=gpus, retry_failed=args.retry_failed, quiet=args.quiet, dashboard=args.dashboard,
                        warp_cache=args.warp_cache, warmup=args.warmup)
    except KeyboardInterrupt:
        import sys

        out = args.out or f"runs/sweep-{spec.name}"
        print(f"warptribo: sweep {spec.name} interrupted; table.csv in {out} lists the finished points; "
              f"run the same command again to resume", file=sys.stderr)
        raise
    failed = res.failed
    print(f"sweep {spec.name}: {res.n_points} points: {res.ok} ok ({res.skipped} already done, {res.ran} run now), "
          f"{len(failed)} failed")
    if res.incomplete:
        print(f"  {len(res.incomplete)} point(s) stopped early (complete: false); run again to continue them")
    for r in failed[:20]:
        print(f"  failed: point {r['index']} ({r['point_id']}) "
              + ", ".join(f"{k}={v!r}" for k, v in r.get("inputs", {}).items()) + f": {r.get('error')}")
    if len(failed) > 20:
        print(f"  ... and {len(failed) - 20} more (see the table)")
    print("table: " + ", ".join(str(p) for p in res.table.values()))
    if res.plots:
        print(f"plots: {len(res.plots)} in {res.out_dir / 'plots'}")
    return 3 if failed else 0
