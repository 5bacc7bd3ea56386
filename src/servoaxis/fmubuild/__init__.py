"""Builds the project's FMUs; one module per kind of FMU."""
from pathlib import Path


def build_all(out):
    """Build every FMU into ``out``; returns the paths written."""
    from . import native, pyfmu

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = list(native.build(out))
    paths += list(pyfmu.build(out))
    return paths
