"""``python -m eo_reference`` is the ``eo-reference`` command."""

from .cli import main

raise SystemExit(main())
