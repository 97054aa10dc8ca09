"""``python -m odobench COMMAND``."""

from odobench.commands.main import main

main()
