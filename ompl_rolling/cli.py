"""Command line: ``ompl-rolling``. Planning commands arrive with the planner; for now ``info``."""

from __future__ import annotations

import argparse
import sys


def _info(_args) -> int:
    import numba
    import numpy

    from . import __version__
    from importlib.metadata import PackageNotFoundError, version
    try:
        ompl_version = version("ompl")
    except PackageNotFoundError:
        ompl_version = "not installed"
    print(f"ompl_rolling {__version__}")
    print("surfaces: sphere, ellipsoid (triaxial), parametric (user chart, compiled with numba)")
    print(f"numpy {numpy.__version__}, numba {numba.__version__}, ompl {ompl_version}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="ompl-rolling", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("info", help="versions and available surfaces").set_defaults(run=_info)
    args = parser.parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
