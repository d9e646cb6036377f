"""``python -m bnp``: the ``bnp`` command."""

from .cli import main

raise SystemExit(main())
