#!/usr/bin/python3
"""wavamr-mpi against the serial wavamr, under mpirun (ctest mpi_convert).

usage: mpi_check.py WAVAMR WAVAMR_MPI WORKDIR

- Makes a synthetic WABBIT file (`wavamr sample wabbit-shell`, two levels, 1408
  blocks of 4^3 cells) and a 2-D one; converts each serially to .vtu (voxel and tetra) and
  with `mpirun -np P wavamr-mpi convert` for P = 1, 2, 3 (3 does not divide the
  block count: an odd split) to .vtkhdf; and serially and with P = 1, 2, 3 to
  Chombo .hdf5 (cell-centred; node-centred with 2), compared by
  chombo_compare.py (h5py: the same boxes as sets and the same values per box;
  yt: the same grids and slice values); halo figures present.
- Each .vtkhdf is compared with the serial .vtu by vtkhdf_compare.py: P = 1 cell
  for cell; P > 1 the same (position, value, level) node set and the same cells
  as sets of node positions, the partition counts in the file, VTK 9.1's reader.
- *.wlt.h5 input (padded 37x29x31 of orders 4 with a periodic axis and 6, a
  2-D field of order 2), voxel, tetra and (orders 2, 4) conforming, P = 1, 2,
  3: the same comparison with the serial .vtu; the leaf shares add up and
  differ by at most one; conforming keeps neighbours' leaves (halo_leaves).
- The --json figures: per-rank blocks add up to the file's, shares differ by at
  most one block, peak RSS and bytes per rank present.
- A corrupt input exits 2 on every rank (each rank's status recorded by a shell
  around it), the message printed once, no output file or temporary left.
- The trap: wavamr-mpi loads the parallel HDF5 and no VTK, wavamr the serial
  HDF5 only (ldd).
Exit 0 when everything holds.
"""
import glob
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe"]


def fail(msg):
    print("mpi_check: FAIL: " + msg)
    sys.exit(1)


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    return r


def main():
    wavamr, wmpi, work = (os.path.abspath(a) for a in sys.argv[1:4])
    os.makedirs(work, exist_ok=True)
    os.chdir(work)
    for f in glob.glob("*"):
        os.remove(f)

    # The trap: one HDF5 per process.
    libs_mpi = run(["ldd", wmpi]).stdout
    libs_ser = run(["ldd", wavamr]).stdout
    if "libhdf5_openmpi" not in libs_mpi or "libhdf5_serial" in libs_mpi or "libvtk" in libs_mpi:
        fail("wavamr-mpi must load the parallel HDF5 and no VTK:\n" + libs_mpi)
    if "libhdf5_openmpi" in libs_ser:
        fail("wavamr loads the parallel HDF5:\n" + libs_ser)

    cases = [("w3.h5", ["sample", "wabbit-shell", "--level", "4", "--bs", "4"], 1408),
             ("w2.h5", ["sample", "wabbit-shell", "--level", "5", "--bs", "4", "--dim", "2"], None)]
    for name, make, nblocks in cases:
        r = run([wavamr] + make + ["-o", name, "--json"])
        if r.returncode != 0:
            fail("wavamr sample: " + r.stderr)
        blocks = json.loads(r.stdout)["blocks"]
        if nblocks and blocks != nblocks:
            fail("%s has %d blocks, expected %d" % (name, blocks, nblocks))
        triples = {}
        for cells in ("voxel", "tetra"):
            vtu = "%s_%s.vtu" % (name, cells)
            r = run([wavamr, "convert", name, "-o", vtu, "--cells", cells])
            if r.returncode != 0:
                fail("serial convert: " + r.stderr)
            for P in (1, 2, 3):
                out = "%s_%s_%d.vtkhdf" % (name, cells, P)
                r = run(MPIRUN + ["-np", str(P), wmpi, "convert", name, "-o", out, "--cells", cells, "--json"])
                if r.returncode != 0:
                    fail("mpirun -np %d: %s" % (P, r.stderr))
                j = json.loads(r.stdout)
                if j["ranks"] != P or len(j["per_rank"]) != P:
                    fail("figures of %d ranks: %s" % (P, j["ranks"]))
                shares = [p["blocks"] for p in j["per_rank"]]
                if sum(shares) != blocks or max(shares) - min(shares) > 1:
                    fail("shares %s of %d blocks" % (shares, blocks))
                for p in j["per_rank"]:
                    if p["peak_rss_bytes"] <= 0 or p["bytes_read"] <= 0 or p["bytes_written"] <= 0:
                        fail("per-rank figures missing: %s" % p)
                if j["bytes"] != os.path.getsize(out):
                    fail("bytes %d, the file has %d" % (j["bytes"], os.path.getsize(out)))
                triples.setdefault(P, []).extend([out, vtu, "zlib"])
            # .pvtu: one raw .vtu piece per rank, written without VTK.
            P = 3 if cells == "voxel" else 2
            out = "%s_%s_%d.pvtu" % (name, cells, P)
            r = run(MPIRUN + ["-np", str(P), wmpi, "convert", name, "-o", out, "--cells", cells, "--json"])
            if r.returncode != 0:
                fail("mpirun -np %d .pvtu: %s" % (P, r.stderr))
            pieces = sorted(glob.glob(out[:-5] + "_*.vtu"))
            if len(pieces) != P:
                fail("%d pieces of %s, expected %d" % (len(pieces), out, P))
            if json.loads(r.stdout)["bytes"] != os.path.getsize(out) + sum(os.path.getsize(x) for x in pieces):
                fail(".pvtu bytes do not count its pieces")
            triples.setdefault(("pvtu", P), []).extend([out, vtu, "none"])
        # Chombo .hdf5 written collectively: the serial file's boxes and values, yt reads it.
        for centering in ("cell", "node"):
            ser = "%s_%s.hdf5" % (name, centering)
            r = run([wavamr, "convert", name, "-o", ser, "--centering", centering, "--json"])
            if r.returncode != 0:
                fail("serial convert to Chombo: " + r.stderr)
            if json.loads(r.stdout).get("via") not in (None, "blocks"):
                fail("the serial Chombo export did not go straight from the blocks: %s" % r.stdout)
            for P in ((1, 2, 3) if centering == "cell" else (2,)):
                out = "%s_%s_%d.hdf5" % (name, centering, P)
                r = run(MPIRUN + ["-np", str(P), wmpi, "convert", name, "-o", out, "--centering", centering, "--json"])
                if r.returncode != 0:
                    fail("mpirun -np %d Chombo: %s" % (P, r.stderr))
                j = json.loads(r.stdout)
                shares = [p["blocks"] for p in j["per_rank"]]
                if j["ranks"] != P or sum(shares) != blocks or max(shares) - min(shares) > 1:
                    fail("Chombo shares %s of %d blocks" % (shares, blocks))
                if j["bytes"] != os.path.getsize(out):
                    fail("Chombo bytes %d, the file has %d" % (j["bytes"], os.path.getsize(out)))
                halo = sum(p["halo_bytes"] for p in j["per_rank"])
                if j["halo_bytes"] != halo or (P > 1) != (halo > 0) or any(p["blocks_held"] < p["blocks"] for p in j["per_rank"]):
                    fail("Chombo halo figures: %s" % j)
                if P > 1 and sum(p["blocks_held"] for p in j["per_rank"]) >= P * blocks:
                    fail("every rank read every block: %s" % [p["blocks_held"] for p in j["per_rank"]])
                r = run(["/usr/bin/python3", os.path.join(HERE, "chombo_compare.py"), ser, out, str(P)])
                print(r.stdout, end="")
                if r.returncode != 0:
                    fail("chombo_compare %s %s: %s%s" % (ser, out, r.stdout, r.stderr))
        for key, t in triples.items():
            P = key[1] if isinstance(key, tuple) else key
            r = run(["/usr/bin/python3", os.path.join(HERE, "vtkhdf_compare.py"), "--parts", str(P)] + t)
            print(r.stdout, end="")
            if r.returncode != 0:
                fail("vtkhdf_compare --parts %d: %s%s" % (P, r.stdout, r.stderr))

    # *.wlt.h5 input: every rank reads the coefficient list, completes the
    # tree and meshes its share of the leaves. Padded 3-D (37x29x31, order 4,
    # x periodic), 2-D (order 2) and order 6; voxel and tetra; P = 1, 2, 3.
    import numpy as np
    z, y, x = np.meshgrid(np.linspace(0, 1, 31), np.linspace(0, 1, 29), np.linspace(0, 1, 37), indexing="ij")
    vol3 = np.exp(-((x - 0.4) ** 2 + (y - 0.5) ** 2 + (z - 0.6) ** 2) / 0.02) + 0.3 * np.sin(6 * x)
    np.save("v3.npy", vol3)
    yy, xx = np.meshgrid(np.linspace(0, 1, 45), np.linspace(0, 1, 53), indexing="ij")
    np.save("v2.npy", np.exp(-((xx - 0.3) ** 2 + (yy - 0.6) ** 2) / 0.01))
    for vol, order, extra in (("v3.npy", "4", ["--periodic", "x"]), ("v2.npy", "2", []), ("v3.npy", "6", [])):
        name = "%s_o%s.wlt.h5" % (vol[:-4], order)
        r = run([wavamr, "encode", vol, "-o", name, "--order", order, "--eps", "1e-3"] + extra)
        if r.returncode != 0:
            fail("wavamr encode: " + r.stderr)
        triples = {}
        # conforming: each rank meshes its leaves inside the context of their neighbours
        for cells in ("voxel", "tetra") + (("conforming",) if order != "6" else ()):
            vtu = "%s_%s.vtu" % (name, cells)
            r = run([wavamr, "convert", name, "-o", vtu, "--cells", cells, "--json"])
            if r.returncode != 0:
                fail("serial convert: " + r.stderr)
            leaves = json.loads(r.stdout)["leaf_cells"]  # the leaves that survive cropping
            for P in (1, 2, 3):
                out = "%s_%s_%d.vtkhdf" % (name, cells, P)
                r = run(MPIRUN + ["-np", str(P), wmpi, "convert", name, "-o", out, "--cells", cells, "--json"])
                if r.returncode != 0:
                    fail("mpirun -np %d %s: %s" % (P, name, r.stderr))
                j = json.loads(r.stdout)
                shares = [p["leaves"] for p in j["per_rank"]]
                if sum(shares) != j["leaves"] or max(shares) - min(shares) > 1 or j["leaves"] != leaves:
                    fail("leaf shares %s of %d (serial %s)" % (shares, j["leaves"], leaves))
                if any(p["field_bytes"] <= 0 for p in j["per_rank"]):
                    fail("field_bytes missing: %s" % j["per_rank"])
                if (cells == "conforming" and P > 1) != any(p["halo_leaves"] > 0 for p in j["per_rank"]) or j["halo_bytes"] != 0:
                    fail("halo figures of %s with %d ranks: %s" % (cells, P, j["per_rank"]))
                triples.setdefault(P, []).extend([out, vtu, "zlib"])
        for P, t in triples.items():
            r = run(["/usr/bin/python3", os.path.join(HERE, "vtkhdf_compare.py"), "--parts", str(P)] + t)
            print(r.stdout, end="")
            if r.returncode != 0:
                fail("vtkhdf_compare --parts %d (%s): %s%s" % (P, name, r.stdout, r.stderr))

    # A corrupt input: status 2 on every rank, one message, nothing left.
    with open("bad.h5", "wb") as f:
        f.write(b"\x89HDF\r\n\x1a\n" + b"not really HDF5" * 10)
    status = "status.txt"
    r = run(MPIRUN + ["-np", "3", "sh", "-c", '"$0" convert bad.h5 -o bad.vtkhdf; echo $? >> ' + status, wmpi])
    codes = open(status).read().split()
    if codes != ["2", "2", "2"]:
        fail("a corrupt input gave the statuses %s, expected 2 on each of 3 ranks" % codes)
    if r.stderr.count("wavamr-mpi:") != 1 or "bad.h5" not in r.stderr:
        fail("the message should name bad.h5 once:\n" + r.stderr)
    if os.path.exists("bad.vtkhdf") or glob.glob(".*tmp*"):
        fail("a file was left behind")
    r = run(MPIRUN + ["-np", "2", wmpi, "convert", "w3.h5", "-o", "x.vtkhdf", "--cells", "conforming"])
    if r.returncode != 2 or r.stderr.count("wavamr-mpi:") != 1 or "conforming" not in r.stderr:
        fail("--cells conforming of WABBIT blocks should be refused once with status 2: %d %s" % (r.returncode, r.stderr))
    r = run(MPIRUN + ["-np", "2", wmpi, "convert", "v2_o2.wlt.h5", "-o", "x.vtkhdf", "--cells", "delaunay"])
    if r.returncode != 2 or r.stderr.count("wavamr-mpi:") != 1 or "delaunay" not in r.stderr:
        fail("--cells delaunay should be refused once with status 2: %d %s" % (r.returncode, r.stderr))
    r = run(MPIRUN + ["-np", "2", wmpi, "convert", "v2_o2.wlt.h5", "-o", "x.hdf5"])
    if r.returncode != 2 or r.stderr.count("wavamr-mpi:") != 1 or os.path.exists("x.hdf5"):
        fail("Chombo of a wavelet file should be refused once with status 2: %d %s" % (r.returncode, r.stderr))
    print("mpi_check: OK")


if __name__ == "__main__":
    main()
