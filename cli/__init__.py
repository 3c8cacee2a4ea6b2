"""The application layer: the `ari-twin` command line, one module per command.

Each command module declares `NAME`, `HELP`, `add_arguments(parser)` and `run(args) -> int`
(see `ari_twin.cli.main.Command`); `main` checks the arguments, then runs the command, and turns the
project's own errors into a one-line message with exit status 2.
"""
