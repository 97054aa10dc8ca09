"""The project's one exception type."""


class OdobenchError(ValueError):
    """Bad input to odobench: the message names the field and the offending value."""
