"""The command lines: one module per ``odobench`` subcommand, ``common`` what they share."""
