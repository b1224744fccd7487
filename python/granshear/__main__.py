"""``python -m granshear``: the ``granshear`` command (:func:`granshear.cli.main`)."""

from .cli import main

if __name__ == "__main__":
    raise SystemExit(main())
