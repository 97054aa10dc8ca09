"""The studies: each a `run(spec) -> Result`; commands call them, reports render their results."""
