"""A VTK / ParaView reader of wavamr wavelet files (``*.wlt.h5``) and WABBIT
files: the AMR mesh ``wavamr convert`` writes, as a vtkUnstructuredGrid.

Plain VTK (Debian's python3-vtk9)::

    from wavamr.vtk_reader import WavamrReader
    r = WavamrReader()
    r.SetFileName("run.wlt.h5"); r.SetCells("voxel"); r.SetEps(1e-3)
    r.Update(); grid = r.GetOutput()

ParaView: load this file as a plugin (Tools > Manage Plugins > Load New, with
the wavamr package on ParaView's Python path); the @smproxy decorators below
then register "wavamr wavelet field reader" for .wlt.h5 and .h5 files. Without
ParaView the decorators do nothing and the class is a plain VTK algorithm.

The mesh is made by the library's conversion (Field.convert to a temporary
.vtu, read back with vtkXMLUnstructuredGridReader), so points, cells and values
are the CLI's, cell for cell.
"""
import os
import tempfile

from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonDataModel import vtkUnstructuredGrid
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

try:
    from paraview.util.vtkAlgorithm import smdomain, smhint, smproperty, smproxy
except ImportError:  # plain VTK: decorators that leave the class as it is
    class _NoDecorators:
        def __getattr__(self, name):
            return lambda *args, **kwargs: (lambda f: f)

    smdomain = smhint = smproperty = smproxy = _NoDecorators()

CELL_KINDS = ("tetra", "voxel", "conforming", "delaunay")


@smproxy.reader(name="WavamrReader", label="wavamr wavelet field reader",
                extensions="wlt.h5 h5", file_description="wavamr wavelet and WABBIT files")
class WavamrReader(VTKPythonAlgorithmBase):
    """Reads a ``*.wlt.h5`` or WABBIT file and outputs its AMR mesh (vtkUnstructuredGrid).

    Properties: FileName; Cells (tetra, voxel, conforming, delaunay; default tetra);
    Eps (level of detail: re-threshold to this eps when larger than the file's own,
    default 0: as stored); MaxLevel (no cells finer than this level, -1: all).
    """

    def __init__(self):
        VTKPythonAlgorithmBase.__init__(self, nInputPorts=0, nOutputPorts=1, outputType="vtkUnstructuredGrid")
        self._file_name = ""
        self._cells = "tetra"
        self._eps = 0.0
        self._max_level = -1
        self._field = None
        self._field_key = None
        self.figures = None  #: the figures of the last conversion (dict), as ``convert --json``

    @smproperty.stringvector(name="FileName")
    @smdomain.filelist()
    @smhint.filechooser(extensions="wlt.h5 h5", file_description="wavamr wavelet and WABBIT files")
    def SetFileName(self, name):
        if name != self._file_name:
            self._file_name = name
            self.Modified()

    def GetFileName(self):
        return self._file_name

    @smproperty.xml("""<StringVectorProperty name="Cells" command="SetCells" number_of_elements="1" default_values="tetra">
        <StringListDomain name="list"><String value="tetra"/><String value="voxel"/>
        <String value="conforming"/><String value="delaunay"/></StringListDomain>
        <Documentation>Cells of the mesh: six tetrahedra per leaf, one voxel, crack-free tetrahedra, or CGAL Delaunay.</Documentation>
        </StringVectorProperty>""")
    def SetCells(self, cells):
        if cells not in CELL_KINDS:
            raise ValueError("Cells: unknown cell kind '%s' (expected %s)" % (cells, ", ".join(CELL_KINDS)))
        if cells != self._cells:
            self._cells = cells
            self.Modified()

    @smproperty.doublevector(name="Eps", default_values=0.0)
    @smdomain.doublerange(min=0.0, max=1.0)
    def SetEps(self, eps):
        if float(eps) != self._eps:
            self._eps = float(eps)
            self.Modified()

    @smproperty.intvector(name="MaxLevel", default_values=-1)
    def SetMaxLevel(self, level):
        if int(level) != self._max_level:
            self._max_level = int(level)
            self.Modified()

    def GetOutput(self):
        """The vtkUnstructuredGrid of the last Update()."""
        return self.GetOutputDataObject(0)

    def _load(self):
        import wavamr
        try:
            st = os.stat(self._file_name)
            key = (os.path.abspath(self._file_name), st.st_mtime_ns, st.st_size)
        except OSError:
            key = None  # wavamr.load says what is wrong (InputError naming the file)
        if key is None or key != self._field_key:
            self._field = wavamr.load(self._file_name)
            self._field_key = key
        return self._field

    def RequestData(self, request, inInfo, outInfo):
        if not self._file_name:
            raise ValueError("WavamrReader: no FileName given")
        field = self._load()
        with tempfile.TemporaryDirectory(prefix="wavamr_reader_") as folder:
            path = os.path.join(folder, "mesh.vtu")
            self.figures = field.convert(path, cells=self._cells, eps=self._eps,
                                         max_level=None if self._max_level < 0 else self._max_level,
                                         compression="none")
            reader = vtkXMLUnstructuredGridReader()
            reader.SetFileName(path)
            reader.Update()
            output = vtkUnstructuredGrid.GetData(outInfo, 0)
            output.ShallowCopy(reader.GetOutput())
        return 1
