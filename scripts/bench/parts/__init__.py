"""The benchmark's parts, one module each: ``run(repeat, **options) -> dict`` of JSON values,
its timings the best of ``repeat`` runs unless the module says otherwise."""
