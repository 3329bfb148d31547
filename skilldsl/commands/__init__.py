"""Subcommands of the skilldsl command line, one module each."""
