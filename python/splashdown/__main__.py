"""``python -m splashdown sweep SPEC.toml ...``: see :func:`splashdown.sweep.main`."""

import sys

from .sweep import main

if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] != "sweep":
        print("usage: python -m splashdown sweep SPEC.toml [--scheduler ADDRESS] [--workers N] [--out DIR] [--csv FILE]", file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[2:]))
