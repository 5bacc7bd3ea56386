"""Builds the project's FMUs; one module per kind of FMU."""

from pathlib import Path


def build_all(out, commissioning=None):
    """Build every FMU into ``out`` (FaultManager.fmu with the commissioning file ``commissioning``
    packed inside, default: the project's); returns the paths written."""
    from . import native, pyfmu

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = list(native.build(out))
    paths += list(pyfmu.build(out, commissioning))
    return paths
