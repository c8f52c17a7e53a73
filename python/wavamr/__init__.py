"""wavamr: wavelet-adaptive PDE solver output to AMR files and images.

The Python face of the C++ library (pybind11, python/src), not of the command
line: the same loaders, conversions and ray caster, with the CLI's options as
keywords and its messages as exceptions.

    import numpy as np, wavamr
    field = wavamr.encode(volume, eps=1e-3, order=4)   # numpy (nz, ny, nx) -> Field
    field = wavamr.load("run.wlt.h5")                  # or WABBIT, .npy, .vti, ...
    u = field.decode()                                 # numpy, finest level
    figures = field.convert("run.vtu", cells="voxel")  # any format, figures as a dict
    image = wavamr.render(field, size=(640, 480))      # numpy (h, w, 3) uint8
    ds = wavamr.to_yt(field)                           # a yt dataset in memory

Errors: :class:`InputError` (a ValueError) for bad input, with the message that
names the file and the problem; RuntimeError for failures while working.
See docs/python.md.
"""
from ._wavamr import Field, InputError, available_memory, encode, load, peak_rss, render, set_threads, threads

__all__ = ["Field", "InputError", "encode", "load", "render", "to_yt", "available_memory", "peak_rss", "set_threads", "threads",
           "WavamrReader"]


def to_yt(field, box_efficiency=0.7, max_box_size=0, field_name=None):
    """A yt dataset in memory (``yt.load_amr_grids``) of the field's AMR levels:
    the boxes and cell-centred values of the Chombo export (see :mod:`wavamr.yt`)."""
    from .yt import to_yt as _to_yt
    return _to_yt(field, box_efficiency=box_efficiency, max_box_size=max_box_size, field_name=field_name)


def __getattr__(name):
    # The VTK reader imports VTK: only when asked for.
    if name == "WavamrReader":
        from .vtk_reader import WavamrReader
        return WavamrReader
    raise AttributeError("module 'wavamr' has no attribute " + repr(name))
