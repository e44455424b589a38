"""``warptribo run SCENE``: run a scene and write summary.json, results.h5 and plots."""

HELP = "run a scene: writes DIR/summary.json, DIR/results.h5 and PNG plots"


def add_arguments(p):
    p.add_argument("scene", help="scene name (see `warptribo list`) or path to a scene TOML file")
    p.add_argument("--preset", "-p", default=None, help="preset of the scene (default: the scene's default)")
    p.add_argument("--device", "-d", default="cpu", help="cpu, cuda or cuda:N (default cpu)")
    p.add_argument("--out", "-o", default=None, help="results folder (default runs/SCENE-PRESET/)")
    p.add_argument("--set", "-s", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scene parameter (repeatable); see `warptribo list --params SCENE`")
    p.add_argument("--resume", metavar="DIR", default=None,
                   help="continue the run in DIR from its last checkpoint (scenes that checkpoint)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")


def parse_sets(items) -> dict:
    from ..errors import InputError

    out = {}
    for item in items:
        if "=" not in item:
            raise InputError(f"--set: {item!r} must look like key=value")
        key, value = item.split("=", 1)
        key = key.strip()
        if not key:
            raise InputError(f"--set: {item!r} has an empty key")
        out[key] = value.strip()
    return out


def main(args) -> int:
    import json

    from ..runner import run_scene

    options = {}
    out = args.out
    if args.resume:
        options["resume"] = True
        out = args.resume
    summary = run_scene(args.scene, args.preset, args.device, out, parse_sets(args.set),
                        quiet=args.quiet, options=options)
    short = {k: v for k, v in summary.items() if not isinstance(v, (list, dict))}
    print(json.dumps(short, indent=1))
    return 0
