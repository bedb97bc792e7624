"""FMI 2.0 co-simulation adapters (pythonfmu) over :mod:`components`."""
