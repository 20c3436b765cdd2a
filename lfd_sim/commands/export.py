"""Export a demonstrations file to a dataset format of the field, or import one back.

    lfd-sim export demos.npz --format robomimic out.hdf5
    lfd-sim export demos.npz --format lerobot out_dir/
    lfd-sim export demos.npz --format robomimic out.hdf5 --cameras agentview wrist --image-size 84
    lfd-sim import out.hdf5 --format robomimic demos.npz

The export replays every demonstration through its task's environment (``lfd_sim.envs``) for the
actions, MuJoCo states and rewards, and with --cameras renders each sample's picture from the named
cameras (every scene has agentview and wrist); the import gives back the demonstrations file bit for bit.
Needs the optional extra: pip install 'lfd_sim[export]' (h5py, pyarrow).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfd_sim.core.cli import add_debug_flag


def _parser(prog: str | None, what: str) -> argparse.ArgumentParser:
    from lfd_sim.exports import FORMATS

    parser = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    if what == "export":
        parser.add_argument("demos", type=Path, help="the demonstrations file (.npz)")
        parser.add_argument("--format", required=True, help=f"one of {list(FORMATS)}")
        parser.add_argument("out", type=Path, help="the file (robomimic) or folder (lerobot) to write")
        parser.add_argument("--cameras", nargs="+", default=[], metavar="CAMERA",
                            help="cameras whose images join the observations, say: agentview wrist (default: none)")
        parser.add_argument("--image-size", type=int, default=84, metavar="N",
                            help="the images' height and width [pixels] (default 84)")
    else:
        parser.add_argument("source", type=Path, help="the exported file (robomimic) or folder (lerobot)")
        parser.add_argument("--format", required=True, help=f"one of {list(FORMATS)}")
        parser.add_argument("out", type=Path, help="the demonstrations file (.npz) to write")
    add_debug_flag(parser)
    return parser


def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    from lfd_sim.data.demofile import describe, load_demonstrations
    from lfd_sim.exports import export

    args = _parser(prog, "export").parse_args(argv)
    demos = load_demonstrations(args.demos)
    path = export(demos, args.format, args.out, cameras=tuple(args.cameras), image_size=args.image_size)
    images = f", images of {' '.join(args.cameras)} at {args.image_size} x {args.image_size}" if args.cameras else ""
    print(f"wrote {path} ({args.format}{images}): {describe(demos)}")
    return 0


def main_import(argv: list[str] | None = None, prog: str | None = None) -> int:
    from lfd_sim.data.demofile import describe, save_demonstrations
    from lfd_sim.exports import import_

    args = _parser(prog, "import").parse_args(argv)
    demos = import_(args.format, args.source)
    path = save_demonstrations(args.out, demos)
    print(f"wrote {path}: {describe(demos)}")
    return 0
