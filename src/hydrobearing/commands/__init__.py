"""Command-line sub-commands of the solver layers (one module per command group)."""
