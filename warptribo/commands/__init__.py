"""Subcommands of the ``warptribo`` command line (see ``warptribo.cli``)."""
