"""wavamr.to_yt: a field's AMR levels as a yt dataset in memory.

The levels and boxes are those of the Chombo export (``field.convert("x.hdf5")``,
io/chombo_export.h): level 0 tiles the domain, level b has cells 2^b times
smaller, each box's values are the field at its cells' centres (exactly: the
trilinear interpolant of the decoded grid, Eq. 1 summation). yt receives the
same boxes through ``yt.load_amr_grids``; no file is written, and every box's
array is a view of the level's values (no copy).
"""
import numpy as np

from ._wavamr import _amr_levels


def amr_grids(field, box_efficiency=0.7, max_box_size=0, field_name=None):
    """The grids ``yt.load_amr_grids`` takes, and its domain.

    :returns: (grid_data, domain_dimensions, bbox, periodicity): grid_data a list of dicts
        with left_edge, right_edge, level, dimensions and the field's values (cells along
        x, y, z; for a 2-D field the two used axes are x, y and z has one cell).
    """
    amr = _amr_levels(field, box_efficiency, max_box_size)
    dim = amr["dim"]
    axes = amr["axes"]
    name = field_name or field.name
    origin = np.zeros(3)
    origin[:dim] = [field.origin[a] for a in axes]
    levels = amr["levels"]
    dx0 = levels[0]["dx"]
    cells = np.ones(3, dtype=np.int64)
    cells[:dim] = amr["domain_cells"]
    right = origin + cells * dx0
    if dim == 2:
        right[2] = origin[2] + dx0  # one cell along the unused axis
    bbox = np.stack([origin, right], axis=1)
    periodicity = tuple(list(amr["periodic"]) + [False] * (3 - dim))
    grids = []
    for level, L in enumerate(levels):
        dx = L["dx"]
        data = L["data"]
        offset = 0
        for lo, hi in zip(L["lo"], L["hi"]):
            n = (hi - lo + 1).astype(np.int64)
            count = int(np.prod(n))
            # Fortran order (i fastest): reshape reversed, transpose to [i, j, k] (a view).
            values = data[offset:offset + count].reshape(tuple(n[::-1])).T
            offset += count
            n3 = np.ones(3, dtype=np.int64)
            n3[:dim] = n
            lo3 = np.zeros(3)
            lo3[:dim] = lo
            left = origin + lo3 * dx
            right_edge = left + n3 * dx
            if dim == 2:
                values = values[:, :, None]
                right_edge[2] = right[2]
            grids.append({"left_edge": left, "right_edge": right_edge, "level": level,
                          "dimensions": n3, name: values})
    return grids, cells, bbox, periodicity


def to_yt(field, box_efficiency=0.7, max_box_size=0, field_name=None):
    """A yt dataset in memory of @p field's AMR levels (``yt.load_amr_grids``).

    :param field: a :class:`wavamr.Field` (3-D or 2-D; a WABBIT field keeps its own leaves).
    :param box_efficiency: box clustering efficiency in (0, 1]. Default 0.7 (the CLI's).
    :param max_box_size: largest box side in cells, 0 for no limit. Default 0.
    :param field_name: the yt field's name. Default: the field's own name.
    :returns: a yt ``StreamDataset`` with one field (``("stream", name)``), lengths in the
        field's world units (code_length = 1).
    """
    import yt
    grids, cells, bbox, periodicity = amr_grids(field, box_efficiency, max_box_size, field_name)
    return yt.load_amr_grids(grids, cells, bbox=bbox, periodicity=periodicity, refine_by=2,
                             length_unit=1.0, geometry="cartesian")
