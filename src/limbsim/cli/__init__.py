"""The ``limbsim`` command line (typer + rich)."""
