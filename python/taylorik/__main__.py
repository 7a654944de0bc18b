"""``python -m taylorik``: the ``taylorik`` command (:func:`taylorik.cli.main`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
