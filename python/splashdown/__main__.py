"""``python -m splashdown sweep SPEC.toml ...`` (see :func:`splashdown.sweep.main`) and
``python -m splashdown study ...`` (see :func:`splashdown.study.main`)."""

import sys

USAGE = (
    "usage: python -m splashdown sweep SPEC.toml [--scheduler ADDRESS] [--workers N] [--out DIR] [--csv FILE]\n"
    "       python -m splashdown study [--mode quick|full] [--scenes DIR] [--scheduler ADDRESS] [--workers N] [--csv FILE]"
)

if __name__ == "__main__":
    command = sys.argv[1] if len(sys.argv) > 1 else ""
    if command == "sweep":
        from .sweep import main
    elif command == "study":
        from .study import main
    else:
        print(USAGE, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[2:]))
