"""python -m quadsmc: the same as the `quadsmc` command."""

from .cli import main

if __name__ == "__main__":
    raise SystemExit(main())
