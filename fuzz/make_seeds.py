"""Writes the seed corpus of the fuzz targets (fuzz/*.cpp) under CORPUS_ROOT/<target>/.
Small files cut from the shared samples when they are there (headsq, ironProt),
else generated; *.wlt.h5 and PNG seeds come from fuzz_seed_writer. Nothing here
is committed: scripts/fuzz runs this. Usage: make_seeds.py CORPUS_ROOT SOURCE_DIR [SHARED_DATA]"""
import io
import os
import subprocess
import sys

import numpy as np

root, src = sys.argv[1], sys.argv[2]
shared = sys.argv[3] if len(sys.argv) > 3 else ""


def put(target, name, data):
    d = os.path.join(root, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# A small piece of the real samples, or a smooth field when they are missing.
head = None
if shared and os.path.exists(os.path.join(shared, "volumes", "headsq_quarter_64x64x93_int16le.raw")):
    raw = np.fromfile(os.path.join(shared, "volumes", "headsq_quarter_64x64x93_int16le.raw"), dtype="<i2").reshape(93, 64, 64)
    head = raw[40:44, 20:28, 24:34].copy()  # (z, y, x) = (4, 8, 10)
if head is None:
    z, y, x = np.mgrid[0:4, 0:8, 0:10]
    head = (1000 * np.sin(0.3 * x + 0.2 * y) + 50 * z).astype("<i2")
iron = None
if shared and os.path.exists(os.path.join(shared, "volumes", "ironProt_68x68x68_uint8.raw")):
    iron = np.fromfile(os.path.join(shared, "volumes", "ironProt_68x68x68_uint8.raw"), dtype="u1").reshape(68, 68, 68)[30:33, 30:36, 30:37].copy()
if iron is None:
    iron = (np.arange(3 * 6 * 7) % 251).astype("u1").reshape(3, 6, 7)

# .npy: dtypes, byte orders, ranks, Fortran order, versions 1 and 2.
arrays = {
    "i2_3d": head, "u1_3d": iron, "f4_2d": head[0].astype("<f4") / 7, "f8_1d": head[0, 0].astype("<f8"),
    "be_f8": head.astype(">f8"), "be_i4": head.astype(">i4"), "u2": head.astype("<u2"), "i8": head.astype("<i8"),
    "fortran": np.asfortranarray(head.astype("<f4")), "fortran2d": np.asfortranarray(head[1].astype("<f8")),
}
for name, a in arrays.items():
    b = io.BytesIO()
    np.save(b, a)
    put("npy", name + ".npy", b.getvalue())
b = io.BytesIO()
np.lib.format.write_array(b, head.astype("<f4"), version=(2, 0))
put("npy", "v2.npy", b.getvalue())

# .raw: 8 option bytes (dims x, y, z as signed bytes; dtype index; endian bits; -; scale bits; -) then data.
types = ["uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"]
for name, a, t, big in (("i2", head, "int16", False), ("u1", iron, "uint8", False), ("f8be", head.astype(">f8"), "float64", True),
                        ("f4", head.astype("<f4"), "float32", False)):
    nz, ny, nx = a.shape
    opts = bytes([nx, ny, nz, types.index(t), 1 if big else 2, 0, 0, 0])
    put("raw", name + ".bin", opts + a.tobytes())

# NRRD: first byte even = attached .nrrd, odd = detached .nhdr (+ "--data--" + data file).
def nrrd_header(a, typ, endian="little", enc="raw", extra="", spacings="spacings: 0.5 1 2\n"):
    nz, ny, nx = a.shape
    return ("NRRD0004\n# seed\ntype: %s\ndimension: 3\nsizes: %d %d %d\n%sendian: %s\nencoding: %s\n%s"
            % (typ, nx, ny, nz, spacings, endian, enc, extra)).encode()
put("nrrd", "attached_i2.bin", b"\x00" + nrrd_header(head, "short") + b"\n" + head.tobytes())
put("nrrd", "attached_be_f4.bin", b"\x00" + nrrd_header(head, "float", "big") + b"\n" + head.astype(">f4").tobytes())
put("nrrd", "attached_ascii.bin", b"\x00" + nrrd_header(iron, "uchar", enc="ascii", extra="space origin: (1,2,3)\n") + b"\n" +
    " ".join(str(v) for v in iron.ravel()).encode() + b"\n")
put("nrrd", "attached_dirs.bin", b"\x00" + nrrd_header(iron, "uint8", extra="space: left-posterior-superior\n"
    "space directions: (2,0,0) (0,3,0) (0,0,4)\nkinds: domain domain domain\nkey:=value\n", spacings="") + b"\n" + iron.tobytes())
import gzip  # noqa: E402
put("nrrd", "attached_gzip.bin", b"\x00" + nrrd_header(head, "short", enc="gzip") + b"\n" + gzip.compress(head.tobytes()))
put("nrrd", "detached.bin", b"\x01" + nrrd_header(head, "int16", extra="line skip: 0\nbyte skip: 0\ndata file: data.raw\n") +
    b"\n--data--\n" + head.tobytes())
put("nrrd", "one_d.bin", b"\x00NRRD0005\ntype: double\ndimension: 1\nsizes: 6\nendian: little\nencoding: raw\n\n" +
    np.arange(6, dtype="<f8").tobytes())

# .vti (VTK's writer; read by our own reader, io/src/vti_reader.cpp): ascii,
# inline binary, appended raw / base64; none, zlib, LZ4, LZMA; UInt32 and
# UInt64 headers; small blocks (several a array, a partial last one).
import vtk  # noqa: E402
from vtk.util import numpy_support  # noqa: E402


def as_bytes(x):
    return x if isinstance(x, (bytes, bytearray)) else x.encode("latin-1", "surrogateescape")


def writer_output(w):
    return as_bytes(w.GetOutputStdString() if hasattr(w, "GetOutputStdString") else w.GetOutputString())


def image(a, vtype):
    img = vtk.vtkImageData()
    nz, ny, nx = a.shape
    img.SetDimensions(nx, ny, nz)
    img.SetOrigin(1.5, -2, 0)
    img.SetSpacing(0.5, 1, 2)
    arr = numpy_support.numpy_to_vtk(a.ravel().astype(vtype), deep=True)
    arr.SetName("u")
    img.GetPointData().SetScalars(arr)
    return img


def vti_bytes(img, mode, compress, encode=False, header="UInt32", block=0):
    w = vtk.vtkXMLImageDataWriter()
    w.SetInputData(img)
    w.WriteToOutputStringOn()
    {"ascii": w.SetDataModeToAscii, "binary": w.SetDataModeToBinary, "appended": w.SetDataModeToAppended}[mode]()
    w.SetEncodeAppendedData(1 if encode else 0)
    if compress is True or compress == "ZLib":
        w.SetCompressorTypeToZLib()
    elif compress:
        getattr(w, "SetCompressorTypeTo" + compress)()
    else:
        w.SetCompressorTypeToNone()
    getattr(w, "SetHeaderTypeTo" + header)()
    if block:
        w.SetBlockSize(block)
    w.Write()
    return writer_output(w)


for mode in ("ascii", "binary", "appended"):
    for compress in (False, True):
        if mode == "ascii" and compress:
            continue
        put("vti", "%s_%s.vti" % (mode, "z" if compress else "n"), vti_bytes(image(head, "int16"), mode, compress))
put("vti", "appended_b64.vti", vti_bytes(image(iron, "float64"), "appended", False, encode=True))
small = head[:3, :5, :7]
for comp in ("LZ4", "LZMA", "ZLib"):
    for mode, enc in (("binary", False), ("appended", False), ("appended", True)):
        put("vti", "%s%s_%s_u64.vti" % (mode, "_b64" if enc else "", comp),
            vti_bytes(image(small, "float32"), mode, comp, encode=enc, header="UInt64", block=64))

# Legacy .vtk and XML .vtu unstructured grids (first byte even = .vtk, odd = .vtu).
pts = vtk.vtkPoints()
for p in ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 1)):
    pts.InsertNextPoint(*p)
ug = vtk.vtkUnstructuredGrid()
ug.SetPoints(pts)
for c in ((0, 1, 2, 3), (1, 2, 3, 4)):
    ids = vtk.vtkIdList()
    for i in c:
        ids.InsertNextId(i)
    ug.InsertNextCell(vtk.VTK_TETRA, ids)
vals = numpy_support.numpy_to_vtk(np.array([0.5, 1.5, 2.5, 3.5, 4.5]), deep=True)
vals.SetName("u")
ug.GetPointData().AddArray(vals)
lv = numpy_support.numpy_to_vtk(np.array([1, 1, 2, 2, 3], dtype=np.uint8), deep=True)
lv.SetName("level")
ug.GetPointData().AddArray(lv)
cl = numpy_support.numpy_to_vtk(np.array([1, 2], dtype=np.uint8), deep=True)
cl.SetName("level")
ug.GetCellData().AddArray(cl)
# Legacy: ASCII and BINARY, versions 4.2 (cell records) and 5.1 (OFFSETS/CONNECTIVITY).
for binary in (False, True):
    for v42 in (False, True):
        w = vtk.vtkUnstructuredGridWriter()
        w.SetInputData(ug)
        w.WriteToOutputStringOn()
        w.SetFileTypeToBinary() if binary else w.SetFileTypeToASCII()
        if v42:
            w.SetFileVersion(42)
        w.Write()
        put("vtk_mesh", "legacy_%s%s.bin" % ("bin" if binary else "ascii", "_42" if v42 else ""), b"\x00" + writer_output(w))
# XML: ascii, inline binary, appended raw and base64; uncompressed, zlib, LZ4,
# LZMA; UInt32 and UInt64 headers; Int32 and Int64 ids (the reader: io/src/vtu_reader.cpp).
k = 0
for mode, enc in (("ascii", False), ("binary", False), ("appended", False), ("appended", True)):
    for comp in ("None", "ZLib", "LZ4", "LZMA"):
        if mode == "ascii" and comp != "None":
            continue
        w = vtk.vtkXMLUnstructuredGridWriter()
        w.SetInputData(ug)
        w.WriteToOutputStringOn()
        getattr(w, "SetDataModeTo" + mode.capitalize())()
        getattr(w, "SetCompressorTypeTo" + comp)()
        w.SetEncodeAppendedData(enc)
        w.SetHeaderTypeToUInt64() if k % 2 else w.SetHeaderTypeToUInt32()
        w.SetIdTypeToInt64() if k % 3 else w.SetIdTypeToInt32()
        if k % 4 == 1:
            w.SetByteOrderToBigEndian()
        w.SetBlockSize(32)
        w.Write()
        put("vtk_mesh", "vtu_%s%s_%s.bin" % (mode, "_b64" if enc else "", comp.lower()), b"\x01" + writer_output(w))
        k += 1

# WABBIT: the independent writer of the tests, small grids.
import tempfile  # noqa: E402
with tempfile.TemporaryDirectory() as t:
    k = 0
    for dim in (2, 3):
        for version in ("new", "old"):
            for mode in ("full", "pruned", "periodic"):
                out = os.path.join(t, "s%d.h5" % k)
                subprocess.check_call([sys.executable, os.path.join(src, "tests", "io", "make_wabbit.py"), out, str(dim), version, "2" if dim == 2 else "0", mode])
                put("wabbit", "s%d.h5" % k, open(out, "rb").read())
                k += 1

# Transfer functions.
put("transfer_function", "ramp.json", b'{"range": [0, 1], "colors": [[0, 0, 0, 1], [1, 1, 0.5, 0]], "opacity": [[0, 0], [1, 0.8]]}')
put("transfer_function", "norange.json", b'{"colors": [[-2, 0.1, 0.2, 0.3], [0, 1, 1, 1], [5, 0, 0, 0]], "opacity": [[-2, 0], [5, 1]]}')
put("transfer_function", "bad.json", b'{"colors": [[0, 0, 0]], "opacity": 3, "extra": null}')

# HDF5 datasets for the FILE.h5:/dataset reader ride on the wavelet-file target
# (its /coarse dataset); h5py adds a plain one with geometry attributes too.
import h5py  # noqa: E402
with tempfile.TemporaryDirectory() as t:
    p = os.path.join(t, "d.h5")
    with h5py.File(p, "w") as f:
        d = f.create_dataset("coarse", data=head.astype("<f4"))
        d.attrs["origin"] = [0.5, 1, 2]
        d.attrs["spacing"] = 0.25
    put("wavelet_file", "h5py_dataset.h5", open(p, "rb").read())
