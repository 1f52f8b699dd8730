"""The ``coro`` commands, one module per family; importing a module registers its commands on
``cli.app.app`` (``cli/main.py`` imports them all)."""
