#!/usr/bin/python3
"""A Chombo file written in parallel against the serial one (mpi_check.py).

usage: chombo_compare.py SERIAL.hdf5 PARALLEL.hdf5 RANKS

- h5py: the same root attributes (levels, components, the wavamr_* notes), per
  level the same dx, ref_ratio and prob_domain, the same boxes as a set, and
  for each box the same values (read through each file's own data:offsets=0;
  the same doubles: the ranks run the serial code). Processors holds ranks in
  [0, RANKS), each rank at least one box when there are as many boxes.
- yt: both files load as ChomboDataset with the same grids per level, and a
  slice through the middle of the domain (finest data, a fixed resolution
  buffer) has the same values.
Exit 0 when everything holds; prints one JSON line of figures.
"""
import json
import sys

import h5py
import numpy as np


def boxes_of(g):
    b = g["boxes"][()]
    names = b.dtype.names
    return [tuple(int(x[n]) for n in names) for x in b]


def per_box(g):
    data = g["data:datatype=0"][()]
    off = g["data:offsets=0"][()]
    return {box: data[off[i]:off[i + 1]] for i, box in enumerate(boxes_of(g))}


def main():
    serial, parallel, ranks = sys.argv[1], sys.argv[2], int(sys.argv[3])
    errors = []
    nboxes = 0
    with h5py.File(serial, "r") as s, h5py.File(parallel, "r") as p:
        for k, v in s.attrs.items():
            if k not in p.attrs:
                errors.append("attribute %s missing" % k)
            elif np.asarray(v).tolist() != np.asarray(p.attrs[k]).tolist():
                errors.append("attribute %s: %r, serial %r" % (k, p.attrs[k], v))
        levels = int(s.attrs["num_levels"])
        for l in range(levels):
            gs, gp = s["level_%d" % l], p["level_%d" % l]
            for k in ("dx", "ref_ratio", "prob_domain"):
                if np.asarray(gs.attrs[k]).tolist() != np.asarray(gp.attrs[k]).tolist():
                    errors.append("level %d %s differs" % (l, k))
            bs, bp = per_box(gs), per_box(gp)
            nboxes += len(bs)
            if set(bs) != set(bp) or len(boxes_of(gp)) != len(bs):
                errors.append("level %d: %d boxes, serial %d (or other boxes)" % (l, len(bp), len(bs)))
                continue
            for box, v in bs.items():
                if v.shape != bp[box].shape or not np.array_equal(v, bp[box]):
                    errors.append("level %d box %s: values differ (max %g)" % (l, box, np.max(np.abs(v - bp[box])) if v.shape == bp[box].shape else -1))
                    break
            procs = gp["Processors"][()]
            if len(procs) != len(bs) or procs.min() < 0 or procs.max() >= ranks:
                errors.append("level %d: Processors %s for %d ranks" % (l, np.unique(procs), ranks))
        used = set()
        for l in range(levels):
            used |= set(int(x) for x in p["level_%d/Processors" % l][()])
        if nboxes >= ranks and used != set(range(ranks)):
            errors.append("ranks that wrote boxes: %s of %d" % (sorted(used), ranks))

    import yt  # noqa: E402

    yt.set_log_level(50)
    dss = [yt.load(f) for f in (serial, parallel)]
    for ds in dss:
        if type(ds).__name__ != "ChomboDataset":
            errors.append("yt loaded a %s" % type(ds).__name__)
    counts = [sorted(int(g.Level) for g in ds.index.grids) for ds in dss]
    if counts[0] != counts[1]:
        errors.append("yt sees other grids per level")
    field = ("chombo", dss[0].field_list[0][1])
    dim = dss[0].dimensionality
    planes = []
    for ds in dss:
        c = ds.domain_center
        if dim == 3:
            sl = ds.slice(2, c[2])
        else:
            sl = ds.slice(2, ds.domain_left_edge[2] + 0.5 * (ds.domain_right_edge[2] - ds.domain_left_edge[2]))
        frb = sl.to_frb(ds.domain_width[0], (64, 64), center=c)
        planes.append(np.asarray(frb[field]))
    if not np.all(np.isfinite(planes[1])) or not np.array_equal(planes[0], planes[1]):
        errors.append("yt slices differ by up to %g" % np.nanmax(np.abs(planes[0] - planes[1])))
    print(json.dumps({"levels": levels, "boxes": nboxes, "ranks": ranks, "slice_values": int(planes[1].size),
                      "slice_range": [float(planes[1].min()), float(planes[1].max())]}))
    if errors:
        print("chombo_compare: " + "\n".join(errors), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
